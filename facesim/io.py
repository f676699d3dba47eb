"""Atomic file writes: a crash never leaves half a file."""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from facesim.errors import UserInputError


@contextmanager
def atomic_target(path: str | os.PathLike[str], suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it over ``path``.

    On any error the temporary file is removed and ``path`` is left as it was. The
    file gets the ordinary permissions of the user's umask.
    """
    target = Path(path)
    if target.is_dir():
        raise UserInputError(str(path), "a file path, got a directory")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent)
    except OSError as err:
        raise UserInputError(str(path), f"a path facesim can write ({err.strerror})") from None
    os.close(fd)
    tmp = Path(name)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes the file private
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: str | os.PathLike[str], payload: bytes) -> Path:
    """Write ``payload`` to ``path`` through a temporary file and a rename."""
    with atomic_target(path) as tmp, tmp.open("wb") as fh:
        fh.write(payload)
        fh.flush()
        os.fsync(fh.fileno())
    return Path(path)


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as indented, key-sorted JSON (byte-identical for equal objects)."""
    text = json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n"
    return atomic_write_bytes(path, text.encode())


def unwritable_reason(path: Path) -> str | None:
    """Why no file could be written at ``path``, or None: its nearest existing folder
    must take a new file (the folders below it are made when the output is written)."""
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        return f"{str(folder)!r} is a file, not a folder"
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as err:
        return f"{str(folder)!r} takes no new file ({err.strerror})"
    return None


def output_file(text: str) -> Path:
    """An argparse type: a file that a command will write, checked before it runs, so a
    long run never ends in an unwritable path."""
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"expected a file path, got the folder {text!r}")
    reason = unwritable_reason(path)
    if reason is not None:
        raise argparse.ArgumentTypeError(
            f"expected a path facesim can write, got {text!r}: {reason}"
        )
    return path


def output_folder(text: str) -> Path:
    """An argparse type: a folder that a command will write into (made if missing),
    checked before it runs."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"expected a folder, got the file {text!r}")
    reason = unwritable_reason(path / "new")
    if reason is not None:
        raise argparse.ArgumentTypeError(
            f"expected a folder facesim can write, got {text!r}: {reason}"
        )
    return path

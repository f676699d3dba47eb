"""The `facesim` command. Thin: it parses arguments and calls the Python API."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from facesim.errors import UserInputError

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"
EXIT_USER_ERROR = 2


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserInputError(self.prog, message)


def default_scenario(name: str) -> Path:
    """A shipped scenario file by name, e.g. ``paper_tsr``."""
    return SCENARIO_DIR / f"{name}.toml"


def _cmd_validate(args: argparse.Namespace) -> int:
    from facesim.validate import all_ok, format_table, validation_rows

    rows = validation_rows(args.scenario, physics=args.physics)
    if args.json:
        print(json.dumps([r.as_json() for r in rows], indent=1))
    else:
        print(format_table(rows))
    return 0 if all_ok(rows) else 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = _Parser(prog="facesim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("validate", help="the model (and physics) against the paper's numbers")
    p.add_argument(
        "scenario",
        nargs="?",
        type=Path,
        default=None,
        help="a TSR scenario (default: scenarios/paper_tsr.toml)",
    )
    p.add_argument("--physics", action="store_true", help="add the pymunk physics values")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=_cmd_validate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: returns the exit code (0 ok, 1 failed check, 2 bad input)."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except UserInputError as err:
        print(f"facesim: error: {err}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("facesim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

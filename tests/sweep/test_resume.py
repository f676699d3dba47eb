"""A sweep killed with SIGKILL part way loses no finished run and resumes to the end."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from facesim.sweep import read_results


def test_killed_sweep_resumes_with_every_row_once(tmp_path: Path, scenario_path: Path) -> None:
    out = tmp_path / "r.parquet"
    command = [
        sys.executable,
        "-m",
        "facesim",
        "sweep",
        str(scenario_path),
        "--vary",
        "face.length_m=15:40:5",
        "--vary",
        "strategy.name=paper,pipelined",
        "--seeds",
        "3",
        "--hours",
        "8",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 30
    while len(list(out.glob("run-*.parquet"))) < 5 and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its pool workers
    proc.wait()
    survivors = len(list(out.glob("run-*.parquet")))
    assert proc.returncode == -signal.SIGKILL
    assert 5 <= survivors < 36, "the kill must land part way through the sweep"
    assert len(read_results(out)) == survivors  # every part file left is a whole run

    rerun = subprocess.run(command, capture_output=True, text=True, check=True)
    assert f"36 runs in {out}: {36 - survivors} run, {survivors} resumed" in rerun.stdout
    rows = read_results(out).to_pylist()
    keys = [(r["face.length_m"], r["strategy.name"], r["seed"]) for r in rows]
    expected = [
        (length, strategy, seed)
        for length in (15, 20, 25, 30, 35, 40)
        for strategy in ("paper", "pipelined")
        for seed in range(3)
    ]
    assert keys == expected
    assert not list(out.glob(".run-*"))

"""The local process pool and a Dask LocalCluster give the same rows."""

from pathlib import Path

import pytest

from facesim.cli import main
from facesim.sweep import read_results


def _rows(path: Path) -> list[dict]:
    return [
        {k: v for k, v in row.items() if "wall" not in k} for row in read_results(path).to_pylist()
    ]


def test_local_and_dask_rows_identical(
    tmp_path: Path, sweep_args: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    local, dask = tmp_path / "local.parquet", tmp_path / "dask.parquet"
    assert main([*sweep_args, "--out", str(local), "--workers", "2"]) == 0
    assert main([*sweep_args, "--out", str(dask), "--engine", "dask", "--workers", "2"]) == 0
    assert "8 runs in" in capsys.readouterr().out
    local_rows, dask_rows = _rows(local), _rows(dask)
    assert len(local_rows) == 8
    assert local_rows == dask_rows
    first = local_rows[0]
    assert (first["face.length_m"], first["strategy.name"], first["seed"]) == (15, "paper", 0)
    assert first["delays.enabled"] is True
    assert first["strategy"] == "paper" and first["fidelity"] == "fast"
    assert first["sim_time_s"] == 7200.0
    assert first["advance_m_per_h"] > 0
    # the pipelined strategy advances faster than the paper's on the same face
    by_case = {(r["face.length_m"], r["strategy.name"], r["seed"]): r for r in local_rows}
    assert by_case[(15, "pipelined", 0)]["advance_m"] > by_case[(15, "paper", 0)]["advance_m"]


def test_rerun_skips_finished_runs(
    tmp_path: Path, sweep_args: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.parquet"
    assert main([*sweep_args, "--out", str(out), "--workers", "1"]) == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("run-*.parquet")}
    capsys.readouterr()
    assert main([*sweep_args, "--out", str(out), "--workers", "1"]) == 0
    assert "8 runs in" in capsys.readouterr().out
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("run-*.parquet")} == before
    # one more seed runs only the four new cases
    more = [*sweep_args, "--seeds", "3"]  # argparse keeps the last --seeds
    assert main([*more, "--out", str(out), "--workers", "1"]) == 0
    assert ": 4 run, 8 resumed" in capsys.readouterr().out
    assert len(read_results(out)) == 12

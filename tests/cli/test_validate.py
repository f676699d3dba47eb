"""`facesim validate`: the table, the JSON and the exit codes."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from facesim.cli import main
from facesim.validate import agrees_to_printed_precision

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_validate_json_every_judged_row_ok(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    by_id = {r["id"]: r for r in rows}
    assert set(rows[0]) >= {"id", "paper", "model", "unit", "ok"}
    assert by_id["push_plateau"]["model"] == pytest.approx(399.6e3, rel=1e-3)
    assert by_id["push_plateau"]["paper"] == pytest.approx(399e3)
    assert by_id["P12d_low"]["unit"] == "Pa"
    assert all(r["ok"] is not False for r in rows)
    assert by_id["eq21_p_min"]["ok"] is None
    assert by_id["eq21_q0_for_0.02"]["model"] == pytest.approx(232.94e6, abs=0.005e6)
    assert by_id["adams_max_error"]["model"] == pytest.approx(1.53, abs=0.01)


def test_printed_precision_rule() -> None:
    assert agrees_to_printed_precision(0.0571, "0.056")  # rounds to 0.057: one digit off
    assert agrees_to_printed_precision(0.2255, "0.22")  # truncates to 0.22
    assert agrees_to_printed_precision(492.9, "492")
    assert not agrees_to_printed_precision(0.0589, "0.056")
    assert not agrees_to_printed_precision(401.6, "399")


def test_bad_cli_argument_is_one_line_exit_2() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "facesim", "validate", "--nope"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1
    assert "Traceback" not in proc.stderr
    assert "--nope" in proc.stderr


def test_validate_physics_rows_beside_the_model(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--physics", "--json"]) == 0
    by_id = {r["id"]: r for r in json.loads(capsys.readouterr().out)}
    for row_id in (
        "push_start",
        "push_plateau",
        "pull_start",
        "pull_plateau",
        "push_fd",
        "pull_fd",
    ):
        row = by_id[row_id]
        assert row["physics"] == pytest.approx(row["model"], rel=5e-3)
        assert row["ok"] is True
    assert by_id["push_plateau"]["physics"] == pytest.approx(399.6e3, rel=5e-3)
    assert by_id["breakaway_P22d_0.19"]["first_mover"] == 1
    assert by_id["breakaway_P22d_0.19"]["first_mover_physics"] == 1
    assert by_id["breakaway_P22d_0.1"]["first_mover_physics"] == 2
    assert by_id["breakaway_P22d_0.1"]["paper"] == pytest.approx(496e3)


def test_validate_another_tsr_has_no_paper_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (SCENARIOS / "paper_tsr.toml").read_text()
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(text.replace("m1 = 18000.0", "m1 = 20000.0"))
    assert "m1 = 20000.0" in heavy.read_text()
    assert main(["validate", str(heavy), "--physics", "--json"]) == 0
    by_id = {r["id"]: r for r in json.loads(capsys.readouterr().out)}
    assert all(r["paper"] is None for r in by_id.values())
    # Support 1 is 2 t heavier: Q11 falls by 2 t·g at the same base pressure, so the
    # breakaway falls by fs·2000·9.81 = 5.9 kN against the paper's TSR.
    assert by_id["push_start"]["model"] == pytest.approx(427.0e3 - 0.3 * 2000 * 9.81, rel=1e-3)
    assert by_id["push_start"]["physics"] == pytest.approx(by_id["push_start"]["model"], rel=5e-3)

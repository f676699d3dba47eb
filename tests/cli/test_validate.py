"""`facesim validate`: the table, the JSON and the exit codes."""

import json
import subprocess
import sys

import pytest

from facesim.cli import main
from facesim.validate import agrees_to_printed_precision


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

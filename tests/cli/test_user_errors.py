"""Every user mistake of issue 15's part A: exit code 2 and one line on stderr that names
the field or argument (and, for a unit slip, the unit it looks like)."""

from pathlib import Path

import pytest

from facesim.cli import main
from facesim.errors import ScenarioError
from facesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
BASE = (ROOT / "scenarios" / "face_30m.toml").read_text()


def _scenario(tmp_path: Path, old: str, new: str) -> str:
    assert old in BASE
    path = tmp_path / "face_30m.toml"  # named after the file: check warns otherwise
    path.write_text(BASE.replace(old, new, 1))
    return str(path)


SCENARIO_SLIPS = [
    (
        "support_1_pressure_pa = 0.1e6",
        "support_1_pressure_pa = 0.1",
        "robots.tsr.drive.support_1_pressure_pa: expected a number in [1000, 1e+08] Pa, "
        "got 0.1; did you mean 0.1e6 Pa (0.1 MPa)?",
    ),
    (
        "support_1_pressure_pa = 0.1e6",
        "support_1_pressure_pa = 0.3e6",
        "robots.tsr.drive.support_1_pressure_pa: expected a start for the balanced rule in "
        "[p_min, p_max] = [0.0212, 0.2050] MPa, got 300000 Pa",
    ),
    (
        'setpoint_rule = "balanced"',
        'setpoint_rule = "paper"',
        None,  # the paper's own setpoints lie in their windows: no error
    ),
    (
        "stable_pressure_pa = 0.2e6",
        "stable_pressure_pa = 0.2",
        "robots.tsr.drive.stable_pressure_pa: expected a number in [1000, 1e+08] Pa, got 0.2; "
        "did you mean 0.2e6 Pa (0.2 MPa)?",
    ),
    (
        "m1 = 18000.0",
        "m1 = 22.0",
        "robots.tsr.m1: expected a number in [100, 1e+06] kg, got 22.0; "
        "did you mean 22e3 kg (22 t)?",
    ),
    (
        "web_depth_m = 0.8 ",
        "web_depth_m = 800 ",
        "face.web_depth_m: expected a number in [0.05, 2] m, got 800; did you mean 0.8 m (800 mm)?",
    ),
    (
        "thrust_limit_n = 600e3",
        "thrust_limit_n = 600",
        "robots.tsr.thrust_limit_n: expected a number in [1000, 1e+08] N, got 600; "
        "did you mean 600e3 N (600 kN)?",
    ),
    (
        "ucs_pa = 4.1e6",
        "ucs_pa = 4.1",
        "face.floor.ucs_pa: expected a number in [10000, 1e+09] Pa, got 4.1; "
        "did you mean 4.1e6 Pa (4.1 MPa)?",
    ),
    (
        "coal_density_kg_m3 = 1350.0",
        "coal_density_kg_m3 = 1.35",
        "face.coal_density_kg_m3: expected a number in [500, 5000] kg/m³, got 1.35; "
        "did you mean 1.35e3 kg/m³ (1.35 t/m³)?",
    ),
]


@pytest.mark.parametrize(("old", "new", "message"), SCENARIO_SLIPS)
def test_scenario_unit_slips(tmp_path, capsys, old, new, message):
    path = _scenario(tmp_path, old, new)
    code = main(["check", path])
    err = capsys.readouterr().err
    if message is None:
        assert code == 0 and err == ""
        return
    assert code == 2
    assert err == f"facesim: error: {message}\n"


def test_paper_rule_setpoint_outside_its_window_names_window_and_unit(tmp_path, capsys):
    text = BASE.replace('setpoint_rule = "balanced"', 'setpoint_rule = "paper"').replace(
        "support_2_pressure_pa = 0.07e6", "support_2_pressure_pa = 70e3 "
    )
    path = tmp_path / "paper_rule.toml"
    path.write_text(text.replace("support_1_pressure_pa = 0.1e6", "support_1_pressure_pa = 0.25e6"))
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err == (
        "facesim: error: robots.tsr.drive.support_1_pressure_pa: expected a pressure in "
        "support 1's window (0.0592, 0.2050] MPa, got 0.25 MPa\n"
    )


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "not_a_folder"
    path.write_text("x")
    return path


CLI_MISTAKES = [
    (
        ["explain", "sbend_articulaton"],
        "NAME: a registered KPI, gate or term, got 'sbend_articulaton'; "
        "did you mean sbend_articulation",
    ),
    (
        ["explain", "zzzz"],
        "NAME: a registered KPI, gate or term, got 'zzzz'; run facesim explain to list them",
    ),
    (["scenarios", "copy", "face_31m", "{tmp}"], "NAME: a shipped scenario (face_15m, face_20m"),
    (
        ["scenarios", "copy", "face_30m", "{file}"],
        "facesim scenarios copy: argument DIR: expected a folder, got the file",
    ),
    # An output that cannot be written is refused before the run, not after it.
    (
        ["run", "face_30m", "--json", "{file}/kpis.json"],
        "facesim run: argument --json: expected a path facesim can write, got "
        "'{file}/kpis.json': '{file}' is a file, not a folder",
    ),
    (
        ["run", "face_30m", "--rrd", "{tmp}"],
        "facesim run: argument --rrd: expected a file path, got the folder '{tmp}'",
    ),
    (
        ["report", "face_30m", "--out", "{file}/deeper/report.html"],
        "facesim report: argument --out: expected a path facesim can write",
    ),
    (
        ["sweep", "face_30m", "--vary", "face.length_m=20,25", "--out", "{file}"],
        "facesim sweep: argument --out: expected a folder, got the file",
    ),
    (
        ["sweep", "face_30m", "--vary", "face.length_m=20,25", "--out", "{file}/results"],
        "facesim sweep: argument --out: expected a folder facesim can write",
    ),
    (
        ["bound", "face_15m", "--json", "{file}/bound.json"],
        "facesim bound: argument --json: expected a path facesim can write",
    ),
    (
        [
            "optimise",
            "face_30m",
            "--vary",
            "robots.platform.crews=1:2",
            "--objective",
            "advance_m",
            "--storage",
            "{file}/study.db",
        ],
        "facesim optimise: argument --storage: expected a path facesim can write",
    ),
    (
        ["sensitivity", "face_30m", "--kpi", "advance_m", "--plot", "{file}/drivers.png"],
        "facesim sensitivity: argument --plot: expected a path facesim can write",
    ),
    (
        ["scenarios", "copy"],
        "facesim scenarios copy: the following arguments are required: NAME, DIR",
    ),
    (["scenarios", "move"], "facesim scenarios: argument action: invalid choice: 'move'"),
    (
        ["run", "face_31m"],
        "facesim run: argument scenario: expected a scenario file or a shipped name (face_15m",
    ),
    (
        ["check", "face_31m"],
        "facesim check: argument scenario: expected a scenario file or a shipped name",
    ),
    (
        ["compare", "face_15m", "--format", "xml"],
        "facesim compare: argument --format: invalid choice: 'xml'",
    ),
    (
        ["run", "face_30m", "--hours", "-1"],
        "facesim run: argument --hours: expected a finite number > 0, got '-1'",
    ),
    (
        ["run", "face_30m", "--seed", "x"],
        "facesim run: argument --seed: expected a whole number >= 0, got 'x'",
    ),
]


@pytest.mark.parametrize(("args", "start"), CLI_MISTAKES)
def test_cli_mistakes(tmp_path, a_file, capsys, args, start):
    args = [a.format(tmp=tmp_path, file=a_file) for a in args]
    assert main(args) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"facesim: error: {start.format(tmp=tmp_path, file=a_file)}")


def test_copy_never_overwrites(tmp_path, capsys):
    assert main(["scenarios", "copy", "face_30m", str(tmp_path)]) == 0
    copied = tmp_path / "face_30m.toml"
    assert copied.read_bytes() == (ROOT / "scenarios" / "face_30m.toml").read_bytes()
    capsys.readouterr()
    copied.write_text("mine")
    assert main(["scenarios", "copy", "face_30m", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"facesim: error: DIR: a new file, but {str(copied)!r} exists already and is never "
        "overwritten; copy under another name with --as NEW\n"
    )
    assert copied.read_text() == "mine"


def test_the_api_names_a_shipped_name_it_does_not_know():
    with pytest.raises(ScenarioError) as info:
        load_scenario("face_31m")
    assert info.value.field == "face_31m"
    assert str(info.value) == (
        "face_31m: expected a scenario file or a shipped name (face_15m, face_20m, face_25m, "
        "face_30m, face_35m, face_40m, panel_30m_600m, paper_tsr): no such file"
    )


def test_an_unwritable_output_from_python_is_a_user_error_naming_the_path(a_file):
    from facesim.errors import UserInputError
    from facesim.io import atomic_write_json

    target = a_file / "kpis.json"
    with pytest.raises(UserInputError) as info:
        atomic_write_json(target, {"advance_m": 1.0})
    assert info.value.field == str(target)
    assert info.value.expected.startswith("a path facesim can write (")
    assert a_file.read_text() == "x"  # the file in the way is left as it was

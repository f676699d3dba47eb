"""The scenario loader: shipped files, every kind of error with its dotted path, overrides."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import pytest

from facesim.errors import ScenarioError
from facesim.model import TsrParams
from facesim.scenario import (
    Scenario,
    ScenarioWarning,
    load_scenario,
    scenario_from_dict,
    with_overrides,
)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = sorted(SCENARIOS.glob("*.toml"))


def _error(table: dict[str, Any]) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(table, "bad")
    return info.value


def test_all_scenarios_are_shipped() -> None:
    names = {p.stem for p in SHIPPED}
    assert names >= {f"face_{n}m" for n in (15, 20, 25, 30, 35, 40)} | {"paper_tsr"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_scenario_loads_without_warning(path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scenario = load_scenario(path)
    assert scenario.name == path.stem
    assert scenario.robots.tsr.model == TsrParams.paper()
    assert scenario.face.web_depth_m == 0.8


def test_face_files_differ_only_in_length() -> None:
    lengths = {}
    for n in (15, 20, 25, 30, 35, 40):
        scenario = load_scenario(SCENARIOS / f"face_{n}m.toml")
        lengths[n] = scenario.face.length_m
        assert scenario.face.roof.criterion == "plate"
        assert scenario.robots.tsr.drive.setpoint_rule == "balanced"
        assert scenario.robots.conveyor.pan_length_m == 1.5
        assert scenario.robots.conveyor.max_articulation_deg == 1.0
    assert lengths == {n: float(n) for n in lengths}


def test_paper_tsr_is_the_section_4_4_drive() -> None:
    s = load_scenario(SCENARIOS / "paper_tsr.toml")
    drive = s.robots.tsr.drive
    assert s.face.roof.criterion == "fixed"
    assert s.face.roof.p_min_fixed_pa == 0.02e6
    assert (drive.support_1_pressure_pa, drive.support_2_pressure_pa) == (0.1e6, 0.07e6)
    assert drive.stable_pressure_pa == 0.2e6
    assert (drive.duration_s, drive.ramp_s, drive.transition_s) == (60.0, 16.0, 10.0)
    assert drive.setpoint_rule == "paper"


def test_shipped_files_match_schema_defaults_where_they_agree() -> None:
    s = load_scenario(SCENARIOS / "face_30m.toml")
    assert s.face == Scenario().face
    assert s.robots.platform == Scenario().robots.platform


def test_missing_tables_take_defaults_and_tsr_keys_map_into_the_model() -> None:
    s = scenario_from_dict({"robots": {"tsr": {"m1": 19_000, "thrust_limit_n": 700e3}}}, "x")
    assert s.robots.tsr.model.m1 == 19_000.0
    assert isinstance(s.robots.tsr.model.m1, float)  # int accepted for float
    assert s.robots.tsr.model.m2 == 16_000.0
    assert s.robots.tsr.thrust_limit_n == 700e3
    assert s.face == Scenario().face
    assert s.name == "x"


def test_top_level_name_overrides_the_file_stem(tmp_path: Path) -> None:
    path = tmp_path / "stem.toml"
    path.write_text('name = "inner"\n[face]\nlength_m = 20\n')
    assert load_scenario(path).name == "inner"


@pytest.mark.parametrize(
    ("table", "path", "expected"),
    [
        # wrong types
        ({"robots": {"tsr": {"m1": True}}}, "robots.tsr.m1", "expected a number, got True"),
        ({"face": {"length_m": "30"}}, "face.length_m", "expected a number, got '30'"),
        ({"face": 5}, "face", "expected a table, got 5"),
        ({"face": {"roof": [1, 2]}}, "face.roof", "expected a table, got an array"),
        ({"robots": {"platform": {"rigs": 2.0}}}, "robots.platform.rigs", "a whole number"),
        ({"delays": {"enabled": 1}}, "delays.enabled", "expected true or false, got 1"),
        ({"run": {"fidelity": 3}}, "run.fidelity", "expected a string, got 3"),
        # unknown keys
        ({"face": {"lenght_m": 30}}, "face.lenght_m", "unknown key (did you mean length_m?)"),
        ({"robots": {"tsr": {"model": {}}}}, "robots.tsr.model", "unknown key"),
        ({"facee": {}}, "facee", "unknown key (did you mean face?)"),
        # NaN, inf and huge values
        ({"face": {"length_m": math.nan}}, "face.length_m", "expected a finite number, got nan"),
        ({"robots": {"tsr": {"S11": math.inf}}}, "robots.tsr.S11", "finite number, got inf"),
        (
            {"robots": {"tsr": {"m1": 5e9}}},
            "robots.tsr.m1",
            "expected a number in [100, 1e+06] kg, got 5000000000.0",
        ),
        ({"run": {"seed": 10**30}}, "run.seed", "expected a whole number <= 9.22337e+18"),
        # out of range
        (
            {"robots": {"tsr": {"m1": -5}}},
            "robots.tsr.m1",
            "expected a number in [100, 1e+06] kg, got -5",
        ),
        ({"face": {"floor": {"c": 1.5}}}, "face.floor.c", "expected a number in (0, 1], got 1.5"),
        ({"robots": {"tsr": {"fs": 3.0}}}, "robots.tsr.fs", "expected a number in (0, 2]"),
        (
            {"robots": {"tsr": {"drive": {"duration_s": 0}}}},
            "robots.tsr.drive.duration_s",
            "in [5, 3600] s, got 0",
        ),
        (
            {"robots": {"conveyor": {"pan_mass_kg": -1}}},
            "robots.conveyor.pan_mass_kg",
            "in [10, 1e+06] kg",
        ),
        # unit slips and percentages (issue 27)
        (
            {"face": {"roof": {"q0_pa": 0.28}}},
            "face.roof.q0_pa",
            "expected a number 0 or in [1000, 1e+09] Pa, got 0.28; did you mean 0.28e6 Pa",
        ),
        (
            {"robots": {"cutter": {"cutting_speed_m_per_min": 0.05}}},
            "robots.cutter.cutting_speed_m_per_min",
            "in [0.2, 60] m/min, got 0.05; did you mean 3 m/min (0.05 m/s)?",
        ),
        ({"robots": {"tsr": {"fs": 30}}}, "robots.tsr.fs", "got 30; did you mean 0.3 (30 %)?"),
        (
            {"transport": {"belt_availability": 95}},
            "transport.belt_availability",
            "in (0, 1], got 95; did you mean 0.95 (95 %)?",
        ),
        (
            {"robots": {"conveyor": {"max_articulation_deg": 0.0175}}},
            "robots.conveyor.max_articulation_deg",
            "in [0.1, 30] deg, got 0.0175; did you mean 1.003 deg (0.0175 rad)?",
        ),
        # enum strings
        ({"face": {"roof": {"criterion": "x"}}}, "face.roof.criterion", "plate, paper, fixed"),
        (
            {"robots": {"tsr": {"drive": {"setpoint_rule": "best"}}}},
            "robots.tsr.drive.setpoint_rule",
            "expected one of paper, balanced, got 'best'",
        ),
        ({"strategy": {"name": "greedy"}}, "strategy.name", "paper, pipelined, bidirectional"),
        ({"run": {"fidelity": "exact"}}, "run.fidelity", "expected one of physics, fast"),
        # TsrParams' own checks, with the dotted path
        ({"robots": {"tsr": {"fs": 0.2}}}, "robots.tsr.fs", "fs must be >= fd"),
        ({"robots": {"tsr": {"m_beam1": 20_000}}}, "robots.tsr.m_beam1", "m_beam1 must be < m1"),
        ({"robots": {"tsr": {"n_cylinders": 3}}}, "robots.tsr.n_cylinders", "even whole number"),
        ({"robots": {"tsr": {"H": 0.5}}}, "robots.tsr.H", "H must exceed H1 + H2"),
    ],
)
def test_field_errors_name_the_dotted_path(table: dict[str, Any], path: str, expected: str) -> None:
    err = _error(table)
    assert err.field == path
    assert str(err).startswith(f"{path}: ")
    assert expected in str(err)
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    ("table", "path", "expected"),
    [
        (
            {"face": {"floor": {"ucs_pa": 0.1e6}}},
            "face.floor.ucs_pa",
            "p_max = C·ucs_pa >= p_min = 0.0212 MPa (roof criterion 'plate'), got p_max = 0.005",
        ),
        (
            {"face": {"length_m": 35, "roof": {"criterion": "paper"}}},
            "face.roof.criterion",
            "'paper' gives -65.21 MPa at face.length_m = 35 m",
        ),
        (
            {"face": {"roof": {"criterion": "fixed", "p_min_fixed_pa": 0.15e6}}},
            "robots.tsr.drive.stable_pressure_pa",
            "support 1 set at it to press the roof with >= p_min = 0.15 MPa, got 0.1017 MPa",
        ),
        (
            {"robots": {"tsr": {"fs": 0.05, "fd": 0.05, "drive": {"a_max": 10}}}},
            "robots.tsr.drive.support_1_pressure_pa",
            "non-empty pressure window for support 1, but it is empty",
        ),
        (
            {"robots": {"tsr": {"m2": 30_000, "fs": 0.1, "fd": 0.1, "drive": {"a_max": 10}}}},
            "robots.tsr.drive.support_2_pressure_pa",
            "non-empty pressure window for support 2, but it is empty",
        ),
        (
            {"robots": {"tsr": {"drive": {"support_1_pressure_pa": 0.3e6}}}},
            "robots.tsr.drive.support_1_pressure_pa",
            "window (0.0592, 0.2050] MPa, got 0.3 MPa",
        ),
        (
            {"robots": {"tsr": {"drive": {"support_2_pressure_pa": 0.03e6}}}},
            "robots.tsr.drive.support_2_pressure_pa",
            "window (0.0386, 0.1761] MPa, got 0.03 MPa",
        ),
        (
            {"robots": {"tsr": {"drive": {"stable_pressure_pa": 0.21e6}}}},
            "robots.tsr.drive.stable_pressure_pa",
            "expected a pressure <= p_max = 0.205 MPa",
        ),
        (
            {"face": {"length_m": 6, "section_width_m": 4}},
            "face.length_m",
            "section (face.section_width_m = 4 m) plus the end supports (2 x 1.5 m) long, 7 m",
        ),
        (
            {"face": {"length_m": 30, "section_width_m": 35}},
            "face.section_width_m",
            "got 35 m",
        ),
        ({"face": {"tsr_width_m": 2.5}}, "face.tsr_width_m", "two TSRs to fit"),
        (
            {"face": {"web_depth_m": 1.0}},
            "robots.tsr.stroke_m",
            "expected a stroke >= face.web_depth_m = 1 m, got 0.9 m",
        ),
        (
            {"face": {"web_depth_m": 0.95}, "robots": {"tsr": {"stroke_m": 1.0}}},
            "robots.conveyor.push_stroke_m",
            "expected a stroke >= face.web_depth_m = 0.95 m, got 0.9 m",
        ),
        (
            {"robots": {"tsr": {"drive": {"ramp_s": 40}}}},
            "robots.tsr.drive.ramp_s",
            "ramp <= duration_s / 2 = 30 s",
        ),
        (
            {"robots": {"tsr": {"drive": {"a_max": 0.001}}}},
            "robots.tsr.drive.a_max",
            "ramp acceleration 0.001136 m/s²",
        ),
        ({"robots": {"end_supports": {"count": 3}}}, "robots.end_supports.count", "even"),
        (
            {"face": {"length_m": 5}},
            "face.length_m",
            "(2 x 1.5 m) long, 7 m, got 5 m",
        ),
        (
            {
                "robots": {
                    "tsr": {"drive": {"setpoint_rule": "balanced", "support_1_pressure_pa": 0.03e6}}
                }
            },
            "robots.tsr.drive.support_1_pressure_pa",
            "expected a setpoint that robots.tsr.drive.setpoint_rule = 'balanced' keeps, got "
            "0.0300 MPa, which the rule would change to 0.0606 MPa",
        ),
        (
            {"robots": {"tsr": {"drive": {"setpoint_rule": "balanced"}, "area_ratio": 10}}},
            "robots.tsr.drive.setpoint_rule",
            "balance push and pull at area ratio 10",
        ),
    ],
)
def test_infeasible_combinations_are_errors(
    table: dict[str, Any], path: str, expected: str
) -> None:
    err = _error(table)
    assert err.field == path
    assert expected in str(err)
    assert "\n" not in str(err)


def test_face_length_outside_short_wall_range_warns() -> None:
    face_40m = load_scenario(SCENARIOS / "face_40m.toml")
    with pytest.warns(ScenarioWarning, match=r"face.length_m: 200 m is outside the 15–40 m"):
        s = face_40m.with_overrides({"face.length_m": 200})
    assert s.face.length_m == 200.0


def test_paper_setpoints_leave_the_window_on_a_200_m_plate_roof() -> None:
    with pytest.raises(ScenarioError, match=r"support 1's window \(0.1422, 0.2050\] MPa"):
        scenario_from_dict({"face": {"length_m": 200}}, "stress")


def test_paper_criterion_off_its_face_length_warns() -> None:
    q0_pa = 238.95e6  # Eq. 21 as printed at b = 30.5 m gives about 0.043 MPa
    table = {"face": {"length_m": 30.5, "roof": {"criterion": "paper", "paper_q0_pa": q0_pa}}}
    with pytest.warns(ScenarioWarning, match="fits only b = 30 m"):
        scenario_from_dict(table, "x")


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"", "expected a scenario, got an empty file"),
        (b"[face\nlength_m = 3", "expected valid TOML"),
        (b"\xff\xfe\x00garbage", "expected UTF-8 TOML, got a bad byte at offset 0"),
        (b"face = 1\nface = 2\n", "expected valid TOML"),
    ],
)
def test_bad_files_name_the_file(tmp_path: Path, content: bytes, expected: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == str(path)
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_file_is_a_scenario_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="shipped name .*: no such file"):
        load_scenario(tmp_path / "nope.toml")


def test_overrides_change_only_their_field_and_validate() -> None:
    base = load_scenario(SCENARIOS / "face_30m.toml")
    s = base.with_overrides({"face.length_m": 20, "robots.tsr.m1": 17_500})
    assert s.face.length_m == 20.0
    assert s.robots.tsr.model.m1 == 17_500.0
    assert s.robots.tsr.model.m2 == base.robots.tsr.model.m2
    assert s.name == base.name
    assert base.face.length_m == 30.0  # frozen original untouched
    assert with_overrides(base, {}) == base


def test_override_of_a_table_merges() -> None:
    s = Scenario().with_overrides({"face.roof": {"criterion": "fixed", "p_min_fixed_pa": 0.03e6}})
    assert s.face.roof.criterion == "fixed"
    assert s.face.roof.p_min_fixed_pa == 0.03e6
    assert s.face.roof.sigma_t_pa == 1.2e6


@pytest.mark.parametrize(
    ("overrides", "path", "expected"),
    [
        ({"robots.tsr.m1": -5}, "robots.tsr.m1", "expected a number in [100, 1e+06] kg, got -5"),
        ({"face.lenght_m": 20}, "face.lenght_m", "unknown key (did you mean length_m?)"),
        ({"nope.length_m": 20}, "nope", "unknown key; expected one of name, face, robots"),
        ({"fcae.length_m": 20}, "fcae", "unknown key (did you mean face?)"),
        ({"face.length_m.x": 20}, "face.length_m", "expected a table to override"),
        ({"face.length_m": True}, "face.length_m", "expected a number, got True"),
        ({"face.web_depth_m": 1.2}, "robots.tsr.stroke_m", "stroke >= face.web_depth_m"),
    ],
)
def test_overrides_are_validated_like_a_file(
    overrides: dict[str, Any], path: str, expected: str
) -> None:
    with pytest.raises(ScenarioError) as info:
        Scenario().with_overrides(overrides)
    assert info.value.field == path
    assert expected in str(info.value)


def test_a_scenarios_hash_is_its_fields_and_stays_in_its_process() -> None:
    """The cached hash equals the fields' hash, an equal scenario's and a changed one's
    differs; a pickled copy (a pool worker's) carries no hash from this process."""
    import pickle
    import subprocess
    import sys

    scenario = load_scenario(SCENARIOS / "face_30m.toml")
    fields = tuple(getattr(scenario, f) for f in scenario.__dataclass_fields__)
    assert hash(scenario) == hash(fields) == hash(load_scenario(SCENARIOS / "face_30m.toml"))
    assert hash(with_overrides(scenario, {"face.length_m": 20})) != hash(scenario)
    blob = pickle.dumps(scenario)
    code = (
        "import pickle, sys; s = pickle.loads(sys.stdin.buffer.read()); "
        "print(hash(s) == hash(tuple(getattr(s, f) for f in s.__dataclass_fields__)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], input=blob, capture_output=True, check=True
    ).stdout
    assert out.strip() == b"True"

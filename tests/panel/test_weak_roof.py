"""A weak roof's short span along a panel: the zone's webs are worked support-first
(immediate forward support: the TSRs drive right behind the cutter, before the conveyor
is pushed), the cutter waits for them (gate roof_unsupported), and the zone is mined
more slowly, not stopped; a span too short even for that stops the face (issue 28).
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

import pytest

from facesim import simulate
from facesim.api import configure
from facesim.cli import main
from facesim.panel.run import run_panel
from facesim.scenario import load_scenario, scenario_from_dict
from facesim.scenario.check import check_report
from facesim.scenario.loader import _to_table
from facesim.scenario.panel_check import format_zones, zone_rows
from facesim.scenario.schema import Scenario
from facesim.scenario.shipped import shipped_path

SPAN = "strategy.max_unsupported_length_m"


def _panel(span_m: float, zone_m: tuple[float, float] = (50.0, 100.0)) -> Scenario:
    """face_30m (its roster and delays) through 150 m with a zone of roof span ``span_m``
    over ``zone_m``."""
    table = _to_table(load_scenario("face_30m"))
    zone = {"from_m": zone_m[0], "to_m": zone_m[1], "name": "weak roof", "set": {SPAN: span_m}}
    table["panel"] = {"length_m": 150.0, "zones": [zone]}
    return scenario_from_dict(table, "weak_roof")


def _zones(span_m: float) -> dict[str, dict[str, Any]]:
    result = run_panel(_panel(span_m), fidelity="fast", seed=0)
    assert result.stop_line is None
    base, zone, after = result.kpis["zones"]
    return {"before": base, "zone": zone, "after": after}


def _assert_support_first_only_in_zone(records: list[Any]) -> None:
    """Cycle 2's drives (1.6 m, before a zone from 4 m) follow their section's push;
    cycle 6's (4.8 m, in it) come before it, in all six sections."""
    by_id = {r.task.id: r for r in records}
    for cycle in (2, 6):
        for s in range(6):
            drive = by_id[f"c{cycle}/advance/s{s}/t0/p1"]
            push = by_id[f"c{cycle}/push/s{s}/n0"]
            assert (drive.end_s <= push.start_s) == (cycle == 6), (cycle, s)


def test_a_zone_of_an_8_m_span_is_passed_and_mined_more_slowly_than_the_one_before() -> None:
    short, control = _zones(8.0), _zones(24.0)
    zone, before = short["zone"], short["before"]
    assert zone["mined_m"] == pytest.approx(50.0)  # passed, not stopped
    # Seed 0: 13.73 m/day in the zone against 14.34 m/day in the 50 m before it, where the
    # same zone at the 24 m span (push-first) runs at 15.33 m/day.
    assert before["advance_m_per_day"] == pytest.approx(14.34, abs=0.01)
    assert zone["advance_m_per_day"] == pytest.approx(13.73, abs=0.01)
    assert control["zone"]["advance_m_per_day"] == pytest.approx(15.33, abs=0.01)
    assert zone["advance_m_per_day"] < before["advance_m_per_day"]
    assert zone["advance_m_per_day"] < control["zone"]["advance_m_per_day"]
    assert control["before"] == before  # the ground before the zone is the same


def test_no_strip_of_the_panel_stays_unsupported_for_4_h() -> None:
    # Issue 23's rule over the whole 150 m panel (seed 0): the longest a strip of cut
    # roof stayed unsupported, per zone: the support-first zone's webs are supported
    # soonest, so the cutter's push-first estimate of a pass (support_before_window_end)
    # does not let them exceed it.
    rows = _zones(8.0)
    assert rows["before"]["roof_open_max_h"] == pytest.approx(3.17, abs=0.01)
    assert rows["zone"]["roof_open_max_h"] == pytest.approx(1.13, abs=0.01)
    assert rows["after"]["roof_open_max_h"] == pytest.approx(1.97, abs=0.01)
    assert max(r["roof_open_max_h"] for r in rows.values()) < 4.0


def test_no_strip_of_the_shipped_panel_stays_unsupported_for_4_h() -> None:
    result = run_panel(load_scenario("panel_30m_600m"), fidelity="fast", seed=0)
    open_h = {z["name"]: z["roof_open_max_h"] for z in result.kpis["zones"]}
    # Seed 0: 2.19 h in the weak roof (support-first); the longest, 3.85 h, at 250-330 m.
    assert open_h["weak roof"] == pytest.approx(2.19, abs=0.01)
    assert max(z["roof_open_max_h"] for z in result.kpis["zones"]) == pytest.approx(3.85, abs=0.01)


def _advance_2_days(span_m: float, seed: int, delays: bool) -> float:
    scenario = load_scenario("face_30m").with_overrides({SPAN: span_m, "delays.enabled": delays})
    return simulate(configure(scenario, days=2.0, fidelity="fast", seed=seed)).kpis["advance_m"]


def test_support_first_costs_advance_only_through_the_delays_of_the_support_work() -> None:
    # Without delays the support-first face at 8 m keeps the push-first face's pace at
    # 24 m: the TSR groups limit both. Support-first, a web is pushed only after its
    # drives (under "paper", after every group's drives and pulls), so the next pass
    # cannot start until the web is supported; push-first it starts behind the first
    # group's push while the others still drive. Delays in the support work (bolting
    # supplies, platform breakdowns, operational stops) then hold the cutter too, instead
    # of being worked through, and each seed loses advance.
    assert _advance_2_days(8.0, 0, False) == _advance_2_days(24.0, 0, False) == pytest.approx(33.6)
    short = [_advance_2_days(8.0, seed, True) for seed in range(4)]
    push_first = [_advance_2_days(24.0, seed, True) for seed in range(4)]
    assert all(a <= b + 1e-9 for a, b in zip(short, push_first, strict=True))
    # Seeds 0-3: 26.6 m against 28.57 m in two calendar days (-6.9 %).
    assert statistics.mean(short) == pytest.approx(26.60, abs=0.01)
    assert statistics.mean(push_first) == pytest.approx(28.57, abs=0.01)


def test_the_zones_webs_drive_before_their_push_and_the_cutter_waits_for_them() -> None:
    scenario = _panel(8.0, (4.0, 100.0))
    records = simulate(configure(scenario, hours=8.0, fidelity="fast")).records
    _assert_support_first_only_in_zone(records)
    held = [r.task.cycle for r in records if r.waited_on == "roof_unsupported"]
    assert held and min(held) == 5  # the zone's first web, at 4.0 m


def test_check_lists_the_zone_as_passable_support_first() -> None:
    scenario = _panel(8.0)
    rows = zone_rows(scenario)
    assert [(r["name"], r["support_order"], r["passable"]) for r in rows] == [
        ("base", "push-first", True),
        ("weak roof", "support-first", True),
        ("base", "push-first", True),
    ]
    text = format_zones(scenario, rows)
    line = next(line for line in text.splitlines() if "weak roof" in line)
    assert line.split()[-2:] == ["support-first", "yes"]


def test_a_span_too_short_even_support_first_stops_the_face_with_exit_3(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    face = shipped_path("face_30m")
    assert face is not None
    path = tmp_path / "weak_roof.toml"
    path.write_text(
        face.read_text()
        + "\n[panel]\nlength_m = 150.0\n\n[[panel.zones]]\nfrom_m = 50.0\nto_m = 100.0\n"
        + f'name = "weak roof"\nset = {{ "{SPAN}" = 3.0 }}\n'
    )
    assert main(["run", str(path), "--panel", "--fidelity", "fast"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(
        "facesim: face held: zone 'weak roof' (50-100 m) cannot be passed: gate "
        "roof_unsupported: max unsupported length 3 m < the 4 m a pass needs even "
        "support-first (the cut section's 2 TSRs of 2 m; push-first needs 24 m); the face "
        "stopped at 50.0 m after "
    )


def test_a_remedy_in_a_support_first_web_starts_at_its_cut_and_holds_support_1() -> None:
    # A soft floor with an 8 m span from the second web on: the floor lies open in front
    # of support 1 once the web is cut (its push comes after the drives), so the
    # treatment starts there, and each section's support 1 waits for it.
    table = _to_table(load_scenario("face_30m").with_overrides({"delays.enabled": False}))
    remedy = {
        "name": "floor treatment",
        "duration_h_per_web": 0.5,
        "set": {"face.floor.ucs_pa": 4.1e6},
    }
    zone = {"face.floor.ucs_pa": 1.15e6, SPAN: 8.0}
    table["panel"] = {
        "length_m": 40.0,
        "zones": [{"from_m": 0.8, "to_m": 40.0, "name": "soft", "set": zone, "remedy": remedy}],
    }
    result = simulate(scenario_from_dict(table, "soft"), hours=4.0, fidelity="fast")
    ground = result.simulation.ground
    assert ground is not None
    by_id = {r.task.id: r for r in result.records}
    for s in range(6):
        run = next(r for r in ground.remedies if r.section == s)  # cycle 1's, the first
        cut, drive = by_id[f"c1/cut/s{s}"], by_id[f"c1/advance/s{s}/t0/p1"]
        assert run.end_s - run.start_s == pytest.approx(1800.0 / 6)
        assert cut.end_s <= run.start_s  # at its cut, or when the crew is free
        assert drive.start_s >= run.end_s - 1e-6
        assert by_id[f"c1/push/s{s}/n0"].start_s >= drive.end_s
    assert by_id["c1/cut/s0"].end_s == pytest.approx(ground.remedies[0].start_s)


def test_strategy_support_first_asks_for_that_order_on_good_ground_too() -> None:
    # face_30m's own 24 m span under bidirectional, seed 0, two calendar days: the drives
    # no longer wait for the S-bend's cut ground, and the face gains 4.07 m (28.73 -> 32.80).
    good = load_scenario("face_30m").with_overrides({"strategy.name": "bidirectional"})
    forced = good.with_overrides({"strategy.support_first": True})
    runs = {}
    for name, scenario in (("push-first", good), ("support-first", forced)):
        runs[name] = simulate(configure(scenario, days=2.0, fidelity="fast", seed=0))
    by_id = {r.task.id: r for r in runs["support-first"].records}
    assert by_id["c3/advance/s2/t0/p1"].end_s <= by_id["c3/push/s2/n0"].start_s
    assert runs["push-first"].kpis["advance_m"] == pytest.approx(28.73, abs=0.01)
    assert runs["support-first"].kpis["advance_m"] == pytest.approx(32.80, abs=0.01)
    # Too short a span stops the face whatever the switch says.
    stopped = forced.with_overrides({SPAN: 3.0, "delays.enabled": False})
    assert simulate(configure(stopped, hours=2.0, fidelity="fast")).kpis["advance_m"] == 0.0


@pytest.mark.parametrize(
    ("overrides", "status", "order"),
    [
        ({}, "ok", "webs worked push-first"),
        ({SPAN: 8.0}, "ok", "webs worked support-first (below it)"),
        (
            {"strategy.support_first": True},
            "ok",
            "webs worked support-first (strategy.support_first)",
        ),
        ({SPAN: 3.0}, "warning", "the face cannot advance"),
    ],
)
def test_check_gives_the_roof_span_and_the_order(
    overrides: dict[str, Any], status: str, order: str
) -> None:
    rows = {r["id"]: r for r in check_report(load_scenario("face_30m").with_overrides(overrides))}
    span = rows["roof_span"]
    assert span["limit"] == 4.0 and span["status"] == status
    assert span["note"] == f"a pass needs 4 m support-first, 24 m push-first; {order}"


def test_a_zone_can_ask_for_support_first_on_a_span_push_first_allows() -> None:
    # face_30m's own 24 m span, with a 50 m zone set to strategy.support_first: only the
    # zone's webs drive before their push, and check lists the order zone by zone.
    table = _to_table(load_scenario("face_30m"))
    zone = {
        "from_m": 4.0,
        "to_m": 100.0,
        "name": "fractured",
        "set": {"strategy.support_first": True},
    }
    table["panel"] = {"length_m": 150.0, "zones": [zone]}
    scenario = scenario_from_dict(table, "fractured")
    orders = [(r["name"], r["support_order"]) for r in zone_rows(scenario)]
    assert orders == [
        ("base", "push-first"),
        ("fractured", "support-first"),
        ("base", "push-first"),
    ]
    records = simulate(configure(scenario, hours=8.0, fidelity="fast")).records
    _assert_support_first_only_in_zone(records)

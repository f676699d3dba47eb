"""Faults in the physics fidelity: a stall fault stalls the drive in pymunk, a wet floor
lowers the measured force and is detected from it (1 h of face_30m)."""

from __future__ import annotations

from pathlib import Path

import pytest

from facesim import load_scenario, simulate
from facesim.api import RunResult
from facesim.plan.tasks import TaskKind

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _run(fault: dict) -> RunResult:
    scenario = load_scenario(SCENARIOS / "face_30m.toml").with_overrides({"faults": [fault]})
    return simulate(scenario, hours=1, fidelity="physics")


def test_stall_fault_stalls_the_drive_in_pymunk_and_is_retried_after_repair() -> None:
    fault = {
        "kind": "stall",
        "at_h": 0.0,
        "section": 1,
        "tsr": 0,
        "force_factor": 0.5,
        "mttr_h": 0.25,
    }
    result = _run(fault)
    stalled = [r for r in result.records if r.outcome.stalled]
    assert len(stalled) == 1
    first = stalled[0]
    assert first.task.kind is TaskKind.ADVANCE and first.task.section == 1
    assert first.task.tsr == 0 and first.task.support == 1
    # pymunk's cylinder reached half its 600 kN thrust and could not follow its stroke.
    assert first.outcome.force_peak_n == pytest.approx(0.5 * 600e3, rel=1e-3)
    assert first.outcome.force_limit_n == pytest.approx(0.5 * 600e3)
    assert first.end_s - first.start_s < 16.0  # stalled on the ramp, before the plateau
    retried = [r for r in result.records if r.task == first.task and not r.outcome.stalled]
    assert retried and retried[0].start_s >= first.end_s + 900.0 - 1e-6
    sim = result.simulation
    model = sim.predictor.advance_at(1, sim.setpoints_by_section[1][0], sim.stable_by_section[1])
    assert retried[0].outcome.force_peak_n == pytest.approx(model.force_peak_n, rel=5e-3)
    assert result.kpis["faults_by_kind"] == {"stall": 1}


def test_wet_floor_lowers_the_measured_force_and_is_detected() -> None:
    fault = {"kind": "wet_floor", "at_h": 0.0, "section": 0, "friction_factor": 0.8}
    result = _run(fault)
    assert result.kpis["faults_by_kind"] == {"wet_floor": 1}
    sim = result.simulation
    drives = [
        r
        for r in result.records
        if r.task.kind is TaskKind.ADVANCE and r.task.section == 0 and r.task.support == 1
    ]
    dry = [
        r
        for r in result.records
        if r.task.kind is TaskKind.ADVANCE and r.task.section == 1 and r.task.support == 1
    ]
    ratio = drives[0].outcome.force_peak_n / dry[0].outcome.force_peak_n
    assert ratio == pytest.approx(0.8, rel=5e-3)
    assert sim.believed_friction[0] == pytest.approx(ratio, rel=1e-6)
    assert sim.believed_friction[1] == 1.0
    assert not [r for r in result.records if r.outcome.stalled or r.outcome.slipped]

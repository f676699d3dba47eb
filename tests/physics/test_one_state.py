"""One state for both fidelities: random mask-legal command sequences, run in lockstep.

A command is mask-legal when its task is ready and every gate is met (what the env's
masks offer), including the cutter's other way to start a pass (a reverse pass or a
flit, under ``pipelined`` and ``bidirectional``) and a push of half a pass. Each step
starts a random subset of the legal commands in both fidelities, then moves both
clocks to the next event, as an env step does. After every step both fidelities must
offer the same commands, and agree on the face state.
"""

from __future__ import annotations

import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from facesim.api import configure
from facesim.physics.executor import PhysicsExecutor
from facesim.plan.tasks import Task, TaskKind
from facesim.scenario import load_scenario
from facesim.scenario.layout import FaceLayout
from facesim.sim import Simulation

STEPS = 150
#: Sequences per run: 200 in ``make test``; benchmarks/bench_one_state.py runs 1000.
EXAMPLES = int(os.environ.get("FACESIM_ONE_STATE_EXAMPLES", "200"))
MAX_WAIT_S = 600.0  # the env's longest step while agents wait
TOL_M = 1e-3
#: ``pipelined`` and ``bidirectional`` run at their default depth (two groups at once)
#: and at depth 1.
_SCENARIOS = {
    (name, delays, strategy, depth): load_scenario(name).with_overrides(
        {"delays.enabled": delays, "strategy.name": strategy, "strategy.pipeline_depth": depth}
    )
    for name in ("face_15m", "face_40m")
    for delays in (False, True)
    for strategy in ("paper", "pipelined", "bidirectional")
    for depth in (1, 2)
}


def _legal(sim: Simulation) -> list[tuple[Task, float | None]]:
    """The legal commands: (task, a push's stroke, None for the rest of its pass)."""
    legal: list[tuple[Task, float | None]] = []
    for task in sim.ready_tasks():
        if sim.gate(task) is None:
            legal.append((task, None))
        if task.kind is TaskKind.PUSH and not sim.pass_pushed_m[task.section]:
            half = sim.predictor.push_stroke_m() / 2
            if sim.gate(task, stroke_m=half) is None:
                legal.append((task, half))
    other = sim.pass_alternative()
    if other is not None and sim.gate(other) is None:
        legal.append((other, None))
    return legal


def _startable(sim: Simulation, task: Task) -> bool:
    """Still ready: taking one way to start a pass drops the other's first task."""
    return task in sim.ready_since or task == sim.pass_alternative()


def _moving(sim: Simulation, kinds: tuple[TaskKind, ...]) -> set[int]:
    return {task.section for task in sim.running if task.kind in kinds}


def _assert_one_state(fast: Simulation, physics: Simulation, step: int) -> None:
    """The states agree within 1 mm, and the stepped world agrees with its state."""
    where = f"step {step}, t = {physics.t:.2f} s"
    a, b = np.array(fast.state.support_x_m), np.array(physics.state.support_x_m)
    assert np.abs(a - b).max() <= TOL_M, where
    assert np.abs(np.diff(a, axis=1) - np.diff(b, axis=1)).max() <= TOL_M, where  # extensions
    lines_f, lines_p = (
        np.array(fast.state.conveyor_offset_m),
        np.array(physics.state.conveyor_offset_m),
    )
    assert np.abs(lines_f - lines_p).max() <= TOL_M, where
    assert fast.state.cut_depth_m == physics.state.cut_depth_m, where
    world = physics.executor.world
    lay = physics.layout
    measured = world.tsr_x_m() - np.array([lay.support_1_x_m, lay.support_2_x_m])
    # The world steps a move when it starts: a TSR whose group still moves is ahead of it.
    busy = _moving(physics, (TaskKind.ADVANCE, TaskKind.PULL, TaskKind.PUSH))
    settled = [j for j in range(lay.n_tsrs) if int(lay.tsr_section[j]) not in busy]
    assert np.abs(measured[settled] - b[settled]).max(initial=0.0) <= TOL_M, where
    extension = np.diff(measured[:, ::-1], axis=1)
    assert (extension >= -TOL_M).all() and (extension <= lay.web_depth_m + 0.1 + TOL_M).all()
    # Each section's pans under its TSRs lie on its conveyor line, or ahead of it where a
    # neighbour's S-bend laid them, never ahead of the furthest line within the bend.
    pushing = _moving(physics, (TaskKind.PUSH,))
    pans = world.push_pan_offsets_m()
    window = lay.sbend_min_pans * lay.pan_length_m / lay.section_width_m + 1
    for j in range(lay.n_tsrs):
        s = int(lay.tsr_section[j])
        near = [k for k in range(lay.n_sections) if abs(k - s) <= window]
        if any(k in pushing for k in near):
            continue
        assert lines_p[s] - TOL_M <= pans[j] <= lines_p[near].max() + TOL_M, (where, j)


def _lockstep(name: str, delays: bool, strategy: str, depth: int, seed: int) -> None:
    base = _SCENARIOS[name, delays, strategy, depth]
    fast_sc, physics_sc = configure(base, fidelity="fast"), configure(base, fidelity="physics")
    fast = Simulation(fast_sc, seed=seed, debug=True)
    executor = PhysicsExecutor(physics_sc, FaceLayout.from_scenario(physics_sc))
    physics = Simulation(physics_sc, executor, seed=seed, debug=True)
    rng = np.random.default_rng(seed)
    patient = rng.random() < 0.5  # a patient cutter never flits: it waits to cut back
    horizon = 24 * 3600.0
    for step in range(STEPS):
        legal = _legal(fast)
        assert legal == _legal(physics), f"step {step}: the masks differ"
        share = rng.random()
        for task, stroke in [c for c in legal if rng.random() < share]:
            if not _startable(fast, task):
                assert not _startable(physics, task)
                continue
            if task.kind is TaskKind.FLIT and patient:
                continue
            # An earlier command of the step may pre-empt it (the same push's other size).
            reason = fast.gate(task, stroke_m=stroke)
            assert reason == physics.gate(task, stroke_m=stroke)
            if reason is None:
                fast.start(task, stroke_m=stroke)
                physics.start(task, stroke_m=stroke)
        until = min(horizon, fast.t + MAX_WAIT_S)
        fast.advance(until)
        physics.advance(until)
        assert abs(fast.t - physics.t) < 1e-6, f"step {step}: the clocks differ"
        _assert_one_state(fast, physics, step)


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    name=st.sampled_from(["face_15m", "face_40m"]),
    delays=st.booleans(),
    strategy=st.sampled_from(["paper", "pipelined", "bidirectional"]),
    depth=st.sampled_from([1, 2]),
    seed=st.integers(0, 2**31 - 1),
)
def test_random_legal_commands_keep_both_fidelities_in_one_state(
    name: str, delays: bool, strategy: str, depth: int, seed: int
) -> None:
    _lockstep(name, delays, strategy, depth, seed)

"""The env's own contract: scheduler equivalence, masks both ways, rewards, layout, render."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import facesim.env as face_env
from facesim import load_scenario, simulate
from facesim.env import ACTIONS, OBS_FIELDS, REWARD_TERMS, WAIT, scheduler_actions

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _env(name: str, **kwargs: Any) -> face_env.FaceParallelEnv:
    return face_env.parallel_env(
        scenario=SCENARIOS / f"{name}.toml", run__fidelity="fast", **kwargs
    )


def _run_scheduler(env: face_env.FaceParallelEnv, seed: int) -> int:
    env.reset(seed=seed)
    steps = 0
    while env.agents:
        _, _, _, _, infos = env.step(scheduler_actions(env))
        assert not any(i["invalid_action"] for i in infos.values())
        steps += 1
    return steps


@pytest.mark.parametrize(
    ("name", "seed", "delays", "strategy"),
    [
        ("face_15m", 3, False, "paper"),
        ("face_30m", 7, True, "paper"),
        ("face_40m", 11, False, "paper"),
        ("face_20m", 5, True, "pipelined"),
        ("face_25m", 9, True, "bidirectional"),
    ],
)
def test_scheduler_policy_gives_the_kpis_of_simulate(
    name: str, seed: int, delays: bool, strategy: str
) -> None:
    """The scheduler as a policy: where the cutter may start a pass the other way (under
    pipelined and bidirectional), it keeps to the strategy's way."""
    env = _env(name, run__hours=2.0, delays__enabled=delays, strategy__name=strategy)
    steps = _run_scheduler(env, seed)
    got = env.kpis()
    scenario = load_scenario(SCENARIOS / f"{name}.toml").with_overrides(
        {"delays.enabled": delays, "strategy.name": strategy}
    )
    want = simulate(scenario, hours=2.0, seed=seed, fidelity="fast").kpis
    assert steps > 20
    assert got["advance_m"] == want["advance_m"] > 0
    assert got["cycles"] == want["cycles"]
    assert got["gate_refusals"] == want["gate_refusals"]
    assert got["gate_refusals"]["total"] > 0
    assert {k: v for k, v in got.items() if k != "wall_s"} == {
        k: v for k, v in want.items() if k != "wall_s"
    }


def test_random_masked_policy_never_issues_an_invalid_command() -> None:
    env = _env("face_25m", run__hours=8.0)
    observations, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    started = 0
    while env.agents:
        actions = {}
        for agent, obs in observations.items():
            legal = np.flatnonzero(obs["action_mask"])
            actions[agent] = int(rng.choice(legal))
            started += actions[agent] != WAIT
        observations, _, _, _, infos = env.step(actions)
        assert not any(i["invalid_action"] for i in infos.values())
        assert all(i["reward_terms"]["gate_violation"] == 0.0 for i in infos.values())
    assert started > 60
    assert env.kpis()["advance_m"] > 0


def test_a_busy_robot_may_only_wait() -> None:
    env = _env("face_20m")
    env.reset(seed=0)
    for _ in range(100):
        observations, *_ = env.step(scheduler_actions(env))
        if env.sim.busy_until["cutter"] > env.sim.t:
            break
    assert env.sim.busy_until["cutter"] > env.sim.t
    cutter = observations["cutter_0"]
    assert cutter["action_mask"].tolist() == [1] + [0] * (len(ACTIONS) - 1)
    assert cutter["observation"][OBS_FIELDS.index("busy")] == 1.0
    assert cutter["observation"][OBS_FIELDS.index("busy_remaining_h")] > 0


def test_ignoring_the_mask_is_penalised_and_not_applied() -> None:
    env = _env("face_20m")
    observations, _ = env.reset(seed=0)
    assert observations["group_0"]["action_mask"][ACTIONS.index("push")] == 0
    refusals = sum(env.sim.refusals.values())
    _, rewards, _, _, infos = env.step(
        {"group_0": ACTIONS.index("push"), "platform_0": ACTIONS.index("cut"), "cutter_0": 99}
    )
    weight = env.scenario.reward.gate_violation
    assert infos["group_0"]["invalid_action"]
    assert infos["group_0"]["invalid_reason"].startswith("no_ready_task:push") or (
        infos["group_0"]["invalid_reason"] == "uncut_ground"
    )
    assert infos["platform_0"]["invalid_reason"] == "not_this_agents_command:cut"
    assert infos["cutter_0"]["invalid_reason"] == "out_of_range:99"
    assert infos["group_0"]["reward_terms"]["gate_violation"] == weight
    assert infos["group_1"]["reward_terms"]["gate_violation"] == 0.0
    assert rewards["group_0"] == pytest.approx(rewards["group_1"] + weight)
    assert not env.sim.running  # nothing was started
    assert sum(env.sim.refusals.values()) == refusals


def test_reward_is_the_sum_of_the_weighted_terms() -> None:
    env = _env("face_30m", run__hours=3.0, reward__advance=2.0)
    env.reset(seed=0)
    total_advance = 0.0
    exposure = 0.0
    while env.agents:
        _, rewards, _, _, infos = env.step(scheduler_actions(env))
        for agent, info in infos.items():
            assert tuple(info["reward_terms"]) == REWARD_TERMS
            assert rewards[agent] == pytest.approx(sum(info["reward_terms"].values()))
        total_advance += infos["cutter_0"]["reward_terms"]["advance"]
        exposure += infos["cutter_0"]["reward_terms"]["roof_exposure"]
    kpis = env.kpis()
    assert total_advance == pytest.approx(2.0 * kpis["advance_m"])
    weight = env.scenario.reward.roof_exposure
    assert exposure == pytest.approx(weight * kpis["roof_exposure_total_m2s"] / 3600.0)
    assert exposure < 0


def test_faults_are_counted_in_their_term() -> None:
    env = _env(
        "face_30m",
        run__hours=8.0,
        delays__enabled=True,
        delays__tsr__mtbf_h=2.0,
        delays__cutter__mtbf_h=2.0,
        reward__fault=-5.0,
    )
    env.reset(seed=2)
    faults = 0.0
    while env.agents:
        _, _, _, _, infos = env.step(scheduler_actions(env))
        faults += infos["cutter_0"]["reward_terms"]["fault"]
    kpis = env.kpis()
    events = kpis["faults"] + kpis["delay_events"]  # the term counts both kinds of event
    assert kpis["delay_events"] > 5
    assert faults == -5.0 * events


def test_observation_layout_and_state() -> None:
    env = _env("face_40m")
    observations, _ = env.reset(seed=0)
    assert env.sim.layout.n_sections == 9  # 2 m end zones, 4 m sections
    assert len(env.possible_agents) == 1 + 9 + 9 + 2
    cutter = observations["cutter_0"]["observation"]
    assert cutter.dtype == np.float32 and cutter.shape == (len(OBS_FIELDS),)
    assert cutter[OBS_FIELDS.index("is_cutter")] == 1.0
    assert cutter[OBS_FIELDS.index("ready_task_legal")] == 1.0
    group = observations["group_8"]["observation"]
    assert group[OBS_FIELDS.index("is_group")] == 1.0
    assert group[OBS_FIELDS.index("position")] == pytest.approx(36.0 / 40.0)
    assert group[OBS_FIELDS.index("tsr0_support1_pressure_mpa")] == pytest.approx(0.2)
    assert observations["cutter_0"]["action_mask"][ACTIONS.index("cut")] == 1
    state = env.state()
    assert env.state_space.contains(state)
    # per section 10, per agent busy and 3 ready flags, cutter 2, progress 4, 9 crews
    assert state.shape == (10 * 9 + 4 * 21 + 6 + 9,)


def test_group_sees_its_advance_margin_once_cut() -> None:
    env = _env("face_20m")
    env.reset(seed=0)
    while (
        not env.offers["group_0"]
        or ACTIONS.index("advance_tsr0_support1_set") not in (env.offers["group_0"])
    ):
        observations, *_ = env.step(scheduler_actions(env))
    obs = observations["group_0"]["observation"]
    assert obs[OBS_FIELDS.index("cut_ahead_of_conveyor_m")] == pytest.approx(0.0)
    assert obs[OBS_FIELDS.index("tsr0_support1_lag_m")] == pytest.approx(0.8)
    assert 0.0 < obs[OBS_FIELDS.index("next_force_ratio")] < 1.0
    assert 0.0 < obs[OBS_FIELDS.index("next_friction_margin")] < 10.0


def test_rgb_array_is_a_plan_view() -> None:
    env = _env("face_30m", render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    for _ in range(30):
        env.step(scheduler_actions(env))
    after = env.render()
    assert before.dtype == np.uint8 and before.shape == (240, 640, 3)
    assert not np.array_equal(before, after)
    conveyor = np.all(after == (235, 145, 30), axis=-1)
    lay = env.sim.layout
    span = lay.n_sections * lay.section_width_m / lay.face_length_m
    assert conveyor.any(axis=0).mean() == pytest.approx(span, abs=0.01)  # every section's pans
    assert np.all(after[0] == (30, 30, 30))  # coal ahead of the face at the top


def test_bad_arguments_are_clear_errors() -> None:
    with pytest.raises(ValueError, match="render_mode: expected None, 'human' or 'rgb_array'"):
        _env("face_15m", render_mode="window")
    env = _env("face_15m")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="live agents"):
        env.step({"nobody": 0})


@pytest.mark.parametrize("name", ["face_15m"])
def test_a_random_legal_policy_scores_above_doing_nothing(name: str) -> None:
    """The return is the advance (no cut term): on face_40m a random policy advances
    nothing in a shift, so only the short face is asked to beat doing nothing."""

    def episode(seed: int, random: bool) -> float:
        # Without delays: their fault penalty would swamp a random policy's advance.
        env = _env(name, delays__enabled=False)
        observations, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        total = 0.0
        while env.agents:
            actions = {}
            if random:
                for agent, obs in observations.items():
                    actions[agent] = int(rng.choice(np.flatnonzero(obs["action_mask"])))
            observations, rewards, *_ = env.step(actions)
            total += rewards["cutter_0"]
        return total

    for seed in range(3):
        assert episode(seed, random=False) == 0.0
        assert episode(seed, random=True) > 0.1


def test_every_reward_term_is_registered() -> None:
    from facesim.kpi import registry

    for term, unit in zip(REWARD_TERMS, face_env.REWARD_UNITS, strict=True):
        entry = registry.lookup(f"reward_{term}")
        assert entry.kind == "term"
        assert unit.endswith({"m": "_m", "m²·h": "_m2h", "": "s", "1": "_margin"}[entry.unit])


def test_a_zones_ground_is_what_the_observations_see() -> None:
    # face_30m through a panel whose weak roof (span 8 m, not 24 m) starts at the face's
    # first web: the open roof is read against the zone's 8 m (it was read against 24 m),
    # and a drive's predicted margin is the gates' own, from the section's ground model.
    from facesim.env.observe import MARGIN_CAP
    from facesim.scenario import scenario_from_dict
    from facesim.scenario.loader import _to_table
    from facesim.sim.ground import predictor_of

    table = _to_table(load_scenario(SCENARIOS / "face_30m.toml"))
    span = {"strategy.max_unsupported_length_m": 8.0}
    table["panel"] = {
        "length_m": 150.0,
        "zones": [{"from_m": 0.0, "to_m": 100.0, "name": "weak", "set": span}],
    }
    env = face_env.parallel_env(scenario=scenario_from_dict(table, "weak"), run__fidelity="fast")
    env.reset(seed=0)
    sim = env.sim
    web = sim.layout.web_depth_m
    seen_open = seen_drive = False
    for _ in range(400):
        observations, *_ = env.step(scheduler_actions(env))
        if not env.agents:
            break
        cutter = observations["cutter_0"]["observation"]
        fraction = cutter[OBS_FIELDS.index("open_roof_fraction")]
        assert fraction == pytest.approx(sim.exposure.area_m2 / (8.0 * web), rel=1e-6)
        seen_open = seen_open or sim.exposure.area_m2 > 0
        row = next((r for r in sim.ready_rows() if r.task.robots == ("group_0",)), None)
        if row is not None and row.kind.value == "advance":
            predicted = predictor_of(sim, 0).advance_at(
                row.support,
                sim.setpoints_by_section[0][row.support - 1],
                sim.state.setting_pressure_pa[row.tsr][2 - row.support],
                sim.believed_friction[0],
            )
            margin = observations["group_0"]["observation"][
                OBS_FIELDS.index("next_friction_margin")
            ]
            assert margin == pytest.approx(min(predicted.friction_margin, MARGIN_CAP), rel=1e-6)
            seen_drive = True
    assert (seen_open, seen_drive) == (True, True)


def test_a_push_on_a_broken_pan_joint_is_observed_as_stalled() -> None:
    # The observed push outcome follows the section's pan joint: before the fix the
    # episode's first push outcome stood for every later one, broken joints included.
    from facesim.plan.tasks import Task, TaskKind

    env = _env("face_30m")
    env.reset(seed=0)
    observer = env._observer
    push = Task(0, TaskKind.PUSH, 2, passno=0)
    healthy = observer._outcome(push)
    env.sim.state.pan_joint_ok[2] = False
    broken = observer._outcome(push)
    assert (healthy.stalled, broken.stalled) == (False, True)
    assert broken.force_peak_n == broken.force_limit_n  # at the cylinder's limit
    assert healthy.force_peak_n < healthy.force_limit_n
    env.sim.state.pan_joint_ok[2] = True
    assert observer._outcome(push) is healthy

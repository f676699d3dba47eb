"""The PettingZoo parallel environment of the face.

Time is event-driven, like the simulation: a step applies the agents' commands, then
jumps the clock to the next decision point, the first task completion after which some
agent has a legal command. While every free robot is held by its gates, nothing is
asked of the agents, so no step is wasted on a face where nobody can act. Waiting on a
legal command is bounded by ``max_wait_s``: the clock then moves on by at most that
much, so an idle face (nothing running) still advances and waiting agents get to
reconsider.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from facesim.api import configure, make_simulation
from facesim.env.commands import ACTIONS, AGENT_ACTIONS, WAIT, action_of, agent_kind, agent_of
from facesim.env.observe import BOUND, Observer, obs_space
from facesim.env.render import PlanView
from facesim.plan.tasks import Task, robot_ids
from facesim.scenario import load_scenario
from facesim.scenario.schema import Scenario
from facesim.sim import Simulation, face_advance_m

#: The named reward terms, in the order of infos[agent]["reward_terms"].
REWARD_TERMS = ("advance", "roof_exposure", "gate_violation", "fault")


def resolve_scenario(
    scenario: str | os.PathLike[str] | Scenario | None, overrides: Mapping[str, Any]
) -> Scenario:
    """The scenario from a path or a Scenario, with ``__``-separated keyword overrides
    (``run__fidelity="fast"`` is ``run.fidelity``). None is the schema's default face
    in fast fidelity."""
    if scenario is None:
        base = Scenario().with_overrides({"run.fidelity": "fast"})
    elif isinstance(scenario, Scenario):
        base = scenario
    else:
        base = load_scenario(scenario)
    return base.with_overrides({k.replace("__", "."): v for k, v in overrides.items()})


class FaceParallelEnv(ParallelEnv):
    """Every robot of the face as a PettingZoo agent, acting in parallel.

    Agents are the robots themselves (``cutter``, ``group_i``, ``platform_i``,
    ``end_support_left``, ``end_support_right``): each robot has one queue of tasks, so
    one agent per robot can always do what the built-in scheduler does. A platform's
    agent commands its pull (which also occupies its group). Every agent shares the
    Discrete(len(ACTIONS)) vocabulary; its mask allows wait and its legal command.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "facesim_face_v0", "is_parallelizable": True}

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario | None = None,
        max_cycles: int = 10_000,
        render_mode: str | None = None,
        max_wait_s: float = 600.0,
        **overrides: Any,
    ) -> None:
        """Args:
        scenario: a scenario file's path or a loaded Scenario (None: the default face).
        max_cycles: steps before every agent is truncated.
        render_mode: None or "rgb_array".
        max_wait_s: the longest a step lasts when agents wait on legal commands.
        **overrides: dotted scenario overrides, "__" for "." (``run__hours=2``).
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.scenario = resolve_scenario(scenario, overrides)
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.max_wait_s = max_wait_s
        self.horizon_s = self.scenario.run.hours * 3600.0
        self.weights = self.scenario.reward
        self.sim: Simulation = make_simulation(self.scenario)
        self.possible_agents = list(robot_ids(self.sim.layout))
        self.agents = []
        n_actions = len(ACTIONS)
        self.observation_spaces = {
            a: spaces.Dict(
                {
                    "observation": obs_space(),
                    "action_mask": spaces.Box(0, 1, (n_actions,), np.int8),
                }
            )
            for a in self.possible_agents
        }
        self.action_spaces = {a: spaces.Discrete(n_actions) for a in self.possible_agents}
        self._observer = Observer(self.sim, self.possible_agents, self.horizon_s)
        self.state_space = spaces.Box(-BOUND, BOUND, (self._observer.state_size(),), np.float32)
        self._permitted = {a: AGENT_ACTIONS[agent_kind(a)] for a in self.possible_agents}
        self._row = {a: i for i, a in enumerate(self.possible_agents)}
        self._next_seed: int | None = self.scenario.run.seed
        self._seeder = np.random.default_rng(self.scenario.run.seed)
        self._ready: list[tuple[Task, str | None]] = []
        #: Per agent, its legal commands now: action index -> task, in priority order.
        self.offers: dict[str, dict[int, Task]] = {}
        self._masks = np.zeros((len(self.possible_agents), n_actions), np.int8)
        self._plan_view: PlanView | None = None
        self.steps = 0

    def observation_space(self, agent: str) -> spaces.Space:
        """The observation space of ``agent`` (the same object every call)."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        """The action space of ``agent`` (the same object every call)."""
        return self.action_spaces[agent]

    # -- episode ------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """A new shift. ``seed`` seeds the simulation's random delays; without one, the
        first reset uses the scenario's run.seed and later ones draw from the last seed.
        ``options`` is accepted for the API; facesim has none."""
        if seed is not None:
            self._seeder = np.random.default_rng(seed)
            run_seed = seed
        elif self._next_seed is not None:
            run_seed = self._next_seed
        else:
            run_seed = int(self._seeder.integers(2**31))
        self._next_seed = None
        self.sim = make_simulation(configure(self.scenario, seed=run_seed))
        self._observer = Observer(self.sim, self.possible_agents, self.horizon_s)
        self._plan_view = PlanView(self.sim) if self.render_mode == "rgb_array" else None
        self.agents = list(self.possible_agents)
        self.steps = 0
        self._faults_seen = 0
        self._advance_m = 0.0
        self._exposure_m2s = 0.0
        self._run_to_decision(first=True)
        zero = dict.fromkeys(REWARD_TERMS, 0.0)
        infos = {a: self._info(zero, "", "") for a in self.agents}
        return self._observations(), infos

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, Any]]:
        """Apply the agents' commands (absent agents wait) and run to the next decision
        point.

        A command its mask forbids is not applied: it costs the agent one
        ``gate_violation`` and its info says ``invalid_action`` with the reason. A legal
        command that another agent's command of the same step made illegal (say the
        cutter's cut after the group's advance in that section) is ``preempted``: not
        applied, recorded by the simulation as a gate refusal, and not penalised.
        """
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions: expected live agents, got {sorted(unknown)}")
        chosen: dict[Task, str] = {}
        invalid: dict[str, str] = {}
        for agent, action in actions.items():
            index = int(action)
            if index == WAIT:
                continue
            task = self.offers[agent].get(index)
            if task is not None:
                chosen[task] = agent
            else:
                invalid[agent] = self._why_invalid(agent, index)
        preempted = self._apply(chosen)
        self._run_to_decision(first=False)
        self.steps += 1
        shared = self._shared_terms()
        over = self.steps >= self.max_cycles or self.sim.t >= self.horizon_s - 1e-9
        if over:
            self.sim.exposure.finish(self.sim.t)
        observations = self._observations()
        rewards, infos = {}, {}
        for agent in self.agents:
            penalty = self.weights.gate_violation if agent in invalid else 0.0
            terms = dict(shared, gate_violation=penalty)
            rewards[agent] = float(sum(terms.values()))
            infos[agent] = self._info(terms, invalid.get(agent, ""), preempted.get(agent, ""))
        terminations = dict.fromkeys(self.agents, False)
        truncations = dict.fromkeys(self.agents, over)
        if over:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def _why_invalid(self, agent: str, index: int) -> str:
        if not 0 <= index < len(ACTIONS):
            return f"out_of_range:{index}"
        if index not in self._permitted[agent]:
            return f"not_this_agents_command:{ACTIONS[index]}"
        for task, reason in self._ready:
            if agent_of(task) == agent and action_of(task) == index:
                return reason or "unknown"
        return f"no_ready_task:{ACTIONS[index]}"

    def _apply(self, chosen: dict[Task, str]) -> dict[str, str]:
        """Start the chosen tasks and note the held ones, in the scheduler's priority
        order, so that the scheduler's choices reproduce scheduler_policy exactly."""
        sim = self.sim
        preempted: dict[str, str] = {}
        for task, _ in self._ready:
            reason = sim.gate(task)
            if reason is not None:
                sim.note_blocked(task, reason)
                if task in chosen:
                    preempted[chosen[task]] = reason
            elif task in chosen:
                sim.start(task)
        return preempted

    def _run_to_decision(self, first: bool) -> None:
        """Advance the clock until some agent has a legal command, or to the horizon.

        Where nobody can act, the held tasks are noted (as scheduler_policy notes them
        at every event), so gate refusals count the same under both.
        """
        sim = self.sim
        if not first:
            sim.advance(min(self.horizon_s, sim.t + self.max_wait_s))
        while sim.t < self.horizon_s - 1e-9:
            if self._offer():
                return
            for task, reason in self._ready:
                if reason is not None:
                    sim.note_blocked(task, reason)
            sim.advance(self.horizon_s)
        self._ready = []
        self.offers = {a: {} for a in self.possible_agents}
        self._masks[:] = 0
        self._masks[:, WAIT] = 1

    def _offer(self) -> bool:
        """Gate every ready task; fill the masks. True when some command is legal."""
        sim = self.sim
        self._ready = [(task, sim.gate(task)) for task in sim.ready_tasks()]
        offers: dict[str, dict[int, Task]] = {a: {} for a in self.possible_agents}
        masks = self._masks
        masks[:] = 0
        masks[:, WAIT] = 1
        any_legal = False
        for task, reason in self._ready:
            if reason is None:
                agent = agent_of(task)
                index = action_of(task)
                offers[agent].setdefault(index, task)
                masks[self._row[agent], index] = 1
                any_legal = True
        self.offers = offers
        return any_legal

    # -- observations, rewards, infos ---------------------------------------------
    def _observations(self) -> dict[str, Any]:
        first: dict[str, tuple[Task, str | None]] = {}
        for task, reason in self._ready:
            first.setdefault(agent_of(task), (task, reason))
        rows = self._observer.observations([first.get(a) for a in self.possible_agents])
        masks = self._masks.copy()
        return {
            a: {"observation": rows[self._row[a]], "action_mask": masks[self._row[a]]}
            for a in self.agents
        }

    def _shared_terms(self) -> dict[str, float]:
        """The weighted team terms of the last step: advance, roof exposure and faults."""
        sim = self.sim
        advance = face_advance_m(sim)
        ex = sim.exposure
        exposure = ex.total_m2s + ex.area_m2 * (sim.t - ex.last_t)
        faults_now = sum(sim.faults.counts.values())
        faults = faults_now - self._faults_seen
        self._faults_seen = faults_now
        w = self.weights
        terms = {
            "advance": w.advance * (advance - self._advance_m),
            "roof_exposure": w.roof_exposure * (exposure - self._exposure_m2s) / 3600.0,
            "gate_violation": 0.0,
            "fault": w.fault * faults,
        }
        self._advance_m = advance
        self._exposure_m2s = exposure
        return terms

    def _info(self, terms: dict[str, float], invalid: str, preempted: str) -> dict[str, Any]:
        return {
            "reward_terms": terms,
            "invalid_action": bool(invalid),
            "invalid_reason": invalid,
            "preempted": preempted,
            "sim_time_s": self.sim.t,
        }

    # -- state, render, KPIs ------------------------------------------------------
    def state(self) -> np.ndarray:
        """The global state vector (layout in Observer.state)."""
        return self._observer.state()

    def render(self) -> np.ndarray | None:
        """The plan view as an (H, W, 3) uint8 array in "rgb_array" mode."""
        if self._plan_view is None:
            gymnasium.logger.warn("render() without render_mode='rgb_array' draws nothing")
            return None
        return self._plan_view.draw()

    def close(self) -> None:
        """Nothing to release: the env opens no window and no file."""

    def kpis(self) -> dict[str, Any]:
        """The run's KPIs so far, as ``facesim run`` reports them."""
        from facesim.kpi import compute_kpis

        return compute_kpis(self.sim)


def scheduler_actions(env: Any) -> dict[str, int]:
    """The built-in scheduler as env actions: every live agent takes its legal command.

    scheduler_policy starts every ready task whose gates are met, in priority order;
    the env applies commands in that same order and re-checks each gate as it goes, so
    these actions start exactly the tasks scheduler_policy would.
    """
    face: FaceParallelEnv = env.unwrapped
    return {a: next(iter(face.offers[a]), WAIT) for a in face.agents}

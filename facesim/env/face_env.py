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
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from facesim.api import configure, make_simulation
from facesim.env.commands import (
    ACTIONS,
    AGENT_ACTIONS,
    BOLT_FAR,
    LEVELS,
    PUSH_HALF,
    SET_LEVEL,
    WAIT,
    agent_kind,
    level_of,
)
from facesim.env.observe import Observer
from facesim.env.offers import PARAMETER, CommandOffers
from facesim.env.randomize import Ranges, check_ranges, draw
from facesim.env.render import PlanView
from facesim.env.rewards import REWARD_TERMS, REWARD_UNITS, RewardTerms
from facesim.env.views import FaceViews
from facesim.plan.tasks import Task
from facesim.scenario import load_scenario
from facesim.scenario.layout import robot_ids
from facesim.scenario.schema import Scenario
from facesim.sim import Simulation

if TYPE_CHECKING:
    from facesim.viz.live import LiveView


def agent_names(robots: list[str]) -> dict[str, str]:
    """Each robot's agent name, in PettingZoo's ``<type>_<n>`` style: ``cutter_0``,
    ``group_i``, ``platform_i``, and ``endsupport_0`` (left) and ``endsupport_1``
    (right), so that type-based wrappers (SuperSuit's agent_indicator) group them."""
    fixed = {"cutter": "cutter_0", "end_support_left": "endsupport_0"}
    fixed["end_support_right"] = "endsupport_1"
    return {r: fixed.get(r, r) for r in robots}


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


class FaceParallelEnv(CommandOffers, FaceViews, ParallelEnv):
    """Every robot of the face as a PettingZoo agent, acting in parallel.

    Agents are the robots themselves (``cutter_0``, ``group_i``, ``platform_i``,
    ``endsupport_0`` and ``endsupport_1``, see agent_names): each robot has one queue of
    tasks, so one agent per robot can always do what the built-in scheduler does. A
    platform's agent commands its pull (which also occupies its group). Every agent
    shares the Discrete(len(ACTIONS)) vocabulary; its mask allows wait and its legal
    commands.
    """

    metadata = {
        "render_modes": ["human", "rgb_array"],
        "render_fps": 10,
        "name": "facesim_face_v0",
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario | None = None,
        max_cycles: int = 10_000,
        render_mode: str | None = None,
        max_wait_s: float = 600.0,
        flatten_observations: bool = False,
        rerun_url: str | None = None,
        observation_key: str = "observation",
        randomize: Ranges | None = None,
        **overrides: Any,
    ) -> None:
        """Args:
        scenario: a scenario file's path or a loaded Scenario (None: the default face).
        max_cycles: steps before every agent is truncated.
        render_mode: None, "rgb_array" (the plan view as an array) or "human" (streamed
            to a Rerun viewer).
        max_wait_s: the longest a step lasts when agents wait on legal commands.
        flatten_observations: observations are the bare float32 vectors (a Box), and
            the action mask is in ``infos[agent]["action_mask"]``.
        rerun_url: for "human", a running viewer's gRPC URL; None spawns a viewer.
        observation_key: the observation's key beside "action_mask": "observation"
            (PettingZoo's) or "observations" (RLlib's action-masking modules).
        randomize: dotted scenario keys to per-episode ranges, ``(low, high)`` or a list
            (facesim.env.randomize), e.g. ``{"delays.cutter.mtbf_h": (4.0, 12.0)}``; the
            episode's draws are in the reset infos under ``randomized``.
        **overrides: dotted scenario overrides, "__" for "." (``run__hours=2``).
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: expected None, 'human' or 'rgb_array', got {render_mode!r}"
            )
        if observation_key not in ("observation", "observations"):
            raise ValueError(
                "observation_key: expected 'observation' or 'observations', "
                f"got {observation_key!r}"
            )
        self.observation_key = observation_key
        if render_mode == "human":
            from facesim.viz.live import require_viewer  # rerun loads only for a live view

            require_viewer(rerun_url)
        self.scenario = resolve_scenario(scenario, overrides)
        self._ranges = check_ranges(self.scenario, randomize or {})
        self.randomized: dict[str, Any] = {}
        self.max_cycles = max_cycles
        self.render_mode = render_mode
        self.max_wait_s = max_wait_s
        self.flatten_observations = flatten_observations
        self.rerun_url = rerun_url
        self.horizon_s = self.scenario.run.hours * 3600.0
        self.weights = self.scenario.reward
        #: Each reward term's weight, as listed in infos[agent]["reward_weights"].
        self._weights = {term: float(getattr(self.weights, term)) for term in REWARD_TERMS}
        self._rewards = RewardTerms(self.weights)
        self.sim: Simulation = make_simulation(self.scenario)
        self.robots = list(robot_ids(self.sim.layout))
        self.agent_of_robot = agent_names(self.robots)
        self.possible_agents = [self.agent_of_robot[r] for r in self.robots]
        self._agent_set = frozenset(self.possible_agents)
        self.agents = []
        n_actions = len(ACTIONS)
        self._observer = Observer(self.sim, self.robots, self.horizon_s)
        vector = spaces.Box(self._observer.low, self._observer.high, dtype=np.float32)
        mask = spaces.Box(0, 1, (n_actions,), np.int8)
        self.observation_spaces = {
            a: vector
            if flatten_observations
            else spaces.Dict({observation_key: vector, "action_mask": mask})
            for a in self.possible_agents
        }
        self.action_spaces = {a: spaces.Discrete(n_actions) for a in self.possible_agents}
        self.state_space = spaces.Box(
            self._observer.state_low, self._observer.state_high, dtype=np.float32
        )
        self._permitted = {a: AGENT_ACTIONS[agent_kind(r)] for r, a in self.agent_of_robot.items()}
        self._row = {a: i for i, a in enumerate(self.possible_agents)}
        self.np_random, self.np_random_seed = seeding.np_random(None)
        self._ready: list[tuple[Task, str | None]] = []
        #: Per agent (by row), its first ready task and that task's gate reason, or None.
        self._first_ready: list[tuple[Task, str | None] | None] = []
        #: Per agent, its legal commands now: action index -> task, in priority order.
        self.offers: dict[str, Mapping[int, Task]] = {}
        #: The parameter of each offered action: a drive's setting pressure (Pa; None is
        #: the setpoint), a push's stroke (m; None is the rest of its pass) or a bolt's
        #: crew (None: the nearest free one).
        self._setpoints: dict[tuple[str, int], float | str | None] = {}
        #: The cutter's offer of the other way to start the next pass (agent, action, task).
        self._alternative: tuple[str, int, Task] | None = None
        self._masks = np.zeros((len(self.possible_agents), n_actions), np.int8)
        self._wait_only = np.zeros_like(self._masks)
        self._wait_only[:, WAIT] = 1
        self._other_levels = [level for level in range(len(LEVELS)) if level != SET_LEVEL]
        self._agent_rows: dict[Task, tuple[str, int, int]] = {}
        self._last_kpis: dict[str, Any] = {}
        self._plan_view: PlanView | None = None
        self._live: LiveView | None = None
        self.steps = 0
        #: Why the face deadlocked (the held tasks and their gates), "" while it has not.
        self.deadlock = ""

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
        """A new shift. ``seed`` seeds ``np_random`` and the simulation's random delays;
        without one, the shift's seed is drawn from fresh entropy (two unseeded resets give
        two different shifts). ``options`` is accepted for the API; facesim has none.

        The reset infos hold every key a step's infos hold (zero terms, ``dt_s`` 0), so
        that libraries that build their info spec from the reset keep every step's;
        their ``kpis`` are those of the shift that just ended ({} before the first).
        """
        if seed is not None:
            self.np_random, self.np_random_seed = seeding.np_random(seed)
            run_seed = seed
        else:
            self.np_random, self.np_random_seed = seeding.np_random(None)
            run_seed = int(self.np_random.integers(2**31))
        self.run_seed = run_seed
        # The same scenario (seed aside): the new episode shares the gates' model.
        episode, self.randomized = draw(self.scenario, self._ranges, self.np_random)
        self.sim = make_simulation(
            configure(episode, seed=run_seed),
            predictor=None if self._ranges else self.sim.predictor,
        )
        self._observer.attach(self.sim)
        self._agent_rows.clear()
        self._plan_view = PlanView(self.sim) if self.render_mode is not None else None
        if self.render_mode == "human":
            from facesim.viz.live import LiveView  # rerun loads only for a live view

            if self._live is not None:
                self._live.close()
            self._live = LiveView(f"{self.scenario.name}-seed{run_seed}", self.rerun_url)
        self.agents = list(self.possible_agents)
        self.steps = 0
        self.deadlock = ""
        self._rewards = RewardTerms(self.weights)
        self._run_to_decision(first=True)
        self._pending_invalid: dict[str, str] = {}
        observations = self._observations()
        units = dict.fromkeys(REWARD_UNITS, 0.0)
        common = self._common_info(units, 0.0, 0)
        # The shift that just ended keeps its KPIs: vector envs (SuperSuit's) merge the
        # reset's infos over the last step's.
        common["kpis"] = self._last_kpis
        common["randomized"] = dict(self.randomized)
        infos = {agent: dict(common) for agent in self.agents}
        if self.flatten_observations:
            for agent, info in infos.items():
                info["action_mask"] = self._masks[self._row[agent]].copy()
        return observations, infos

    def _common_info(self, units: dict[str, float], dt_s: float, conflicts: int) -> dict:
        """The infos every agent that kept to its mask shares."""
        return {
            "reward_terms": self._rewards.weighted(units),
            "reward_units": units,
            "reward_weights": self._weights,
            "invalid_action": False,
            "invalid_reason": "",
            "preempted": "",
            "conflicts": conflicts,
            "sim_time_s": self.sim.t,
            "dt_s": dt_s,
            "kpis": {},
            "deadlock": "",
            "randomized": self.randomized,
        }

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, Any]]:
        """Apply the agents' commands (absent agents wait) and run to the next decision
        point.

        A command its mask forbids is not applied: it costs the agent one
        ``gate_violation`` and its info says ``invalid_action`` with the reason. A legal
        command that another agent's command of the same step made illegal (say the
        cutter's cut after the group's advance in that section) is ``preempted``: not
        applied, recorded by the simulation as a gate refusal, and not penalised. The
        commands apply in the scheduler's priority order (cycle, then rank in the pass,
        then Task order: cut, push, drives, pull, bolt), so an earlier task wins a
        conflict; ``infos[agent]["conflicts"]`` counts the step's preempted commands.
        The AEC form applies each agent's pick at once instead (``act``), so its masks
        hold as a set. ``dt_s`` is the step's simulated duration (see facesim.env.smdp).
        The last step's infos carry the run's KPIs under ``kpis`` (empty before). Where the agents'
        commands lead to a deadlock (nothing runs, nothing is due, every ready task is
        held by a gate), the step runs to the horizon, every agent is terminated (not
        truncated) and ``infos[agent]["deadlock"]`` names the held tasks and their gates.
        """
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset()")
        if not self._agent_set.issuperset(actions):  # live agents are all of them
            unknown = set(actions) - self._agent_set
            raise ValueError(f"actions: expected live agents, got {sorted(unknown)}")
        chosen: dict[Task, tuple[str, float | str | None]] = {}
        invalid: dict[str, str] = {}
        for agent, action in actions.items():
            index = int(action)
            if index == WAIT:
                continue
            task = self.offers[agent].get(index)
            if task is not None:
                chosen[task] = (agent, self._setpoints[agent, index])
            else:
                invalid[agent] = self._why_invalid(agent, index)
        preempted = self._apply(chosen)
        return self._conclude(invalid, preempted)

    def act(self, agent: str, action: Any) -> None:
        """Apply one agent's command at once, without moving the clock (the AEC form):
        the masks are offered afresh, so the next agent's reflect this pick. ``end_step``
        then runs to the next decision point."""
        index = int(action)
        if index == WAIT:
            return
        task = self.offers[agent].get(index)
        if task is None:
            self._pending_invalid[agent] = self._why_invalid(agent, index)
            return
        value = self._setpoints[agent, index]
        if self._alternative is not None and self._alternative[2] == task:
            self.sim.start(task)  # the pass's other way: its graph changes
        else:
            self.sim.start(task, **{PARAMETER.get(task.kind, "setpoint_pa"): value})
        self._offer()

    def end_step(
        self,
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, Any]]:
        """Finish a step whose commands ``act`` applied one by one (see step)."""
        invalid, self._pending_invalid = self._pending_invalid, {}
        return self._conclude(invalid, {})

    def _conclude(
        self, invalid: dict[str, str], preempted: dict[str, str]
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, Any]]:
        """Run to the next decision point and build the step's returns."""
        t0 = self.sim.t
        self._run_to_decision(first=False)
        self.steps += 1
        units = self._rewards.units(self.sim)
        over = self.steps >= self.max_cycles or self.sim.t >= self.horizon_s - 1e-9
        if over:
            self.sim.exposure.finish(self.sim.t)
        observations = self._observations()
        # Agents that kept to their masks share one terms dict and one units dict.
        common = self._common_info(units, self.sim.t - t0, len(preempted))
        if over:
            common["kpis"] = self._last_kpis = self.kpis()
        common["deadlock"] = self.deadlock
        shared_reward = float(sum(common["reward_terms"].values()))
        rewards = dict.fromkeys(self.agents, shared_reward)
        infos = {agent: common.copy() for agent in self.agents}
        for agent, reason in invalid.items():
            info = infos[agent]
            own = dict(units, gate_violations=1.0)
            info["reward_units"] = own
            info["reward_terms"] = self._rewards.weighted(own)
            info["invalid_action"] = True
            info["invalid_reason"] = reason
            rewards[agent] = float(sum(info["reward_terms"].values()))
        for agent, reason in preempted.items():
            infos[agent]["preempted"] = reason
        if self.flatten_observations:
            for info, mask in zip(infos.values(), self._masks.copy(), strict=True):
                info["action_mask"] = mask
        terminations = dict.fromkeys(self.agents, bool(self.deadlock))
        truncations = dict.fromkeys(self.agents, over and not self.deadlock)
        if over:
            self.agents = []
        return observations, rewards, terminations, truncations, infos


def scheduler_actions(env: Any) -> dict[str, int]:
    """The built-in scheduler as env actions: every live agent takes its first legal
    command at the section's setpoint (drives at the "set" level), pushes whole passes,
    bolts with the nearest free crew and starts every pass the strategy's way.

    scheduler_policy starts every ready task whose gates are met, in priority order;
    the env applies commands in that same order and re-checks each gate as it goes, so
    these actions start exactly the tasks scheduler_policy would.
    """
    face: FaceParallelEnv = face_of(env)
    other = face._alternative
    return {
        a: next(
            (
                i
                for i, task in face.offers[a].items()
                if level_of(i) in (None, SET_LEVEL)
                and i not in (PUSH_HALF, BOLT_FAR)
                and (other is None or task != other[2])
            ),
            WAIT,
        )
        for a in face.agents
    }


def face_of(env: Any) -> FaceParallelEnv:
    """The FaceParallelEnv inside ``env`` (itself, a wrapper of it, or its AEC form)."""
    face = env.unwrapped
    return face if isinstance(face, FaceParallelEnv) else face.env

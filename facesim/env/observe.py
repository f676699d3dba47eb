"""Observation vectors and the global state, as float32 arrays with a fixed layout.

Every agent's observation has the same ``OBS_FIELDS`` layout (so one network can serve
all agents). Lengths are in m, pressures in MPa, times in h. "Own section" is the
agent's section: a group's or platform's own, the cutter's current one, the face-end
section of an end support.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from facesim.env.commands import agent_kind
from facesim.plan.executor import Outcome
from facesim.plan.tasks import Task, TaskKind, group_id
from facesim.scenario import derived
from facesim.scenario.layout import FaceLayout
from facesim.scenario.schema import Scenario
from facesim.sim import Simulation
from facesim.sim.ground import max_unsupported_m, predictor_of

ADVANCE, PUSH, PULL = TaskKind.ADVANCE, TaskKind.PUSH, TaskKind.PULL

#: The observation layout, by index.
OBS_FIELDS: tuple[str, ...] = (
    "is_cutter",  # 0-3: agent kind, one-hot
    "is_group",
    "is_platform",
    "is_end_support",
    "position",  # own y over the face length, 0 (left) to 1 (right)
    "busy",  # 1 while the robot works a task
    "busy_remaining_h",  # until it is free, h
    "has_ready_task",  # a task of this agent's has all its predecessors done
    "ready_task_legal",  # ... and every gate is met: some action is unmasked
    "ready_task_gated",  # ... but a gate (other than busy) holds it
    "cut_ahead_of_conveyor_m",  # own section: cut depth - conveyor offset
    "conveyor_ahead_of_support_1_m",  # conveyor offset - mean support 1 advance
    "tsr0_support1_lag_m",  # cut depth - advance of each support (open roof behind the cut)
    "tsr0_support2_lag_m",
    "tsr1_support1_lag_m",
    "tsr1_support2_lag_m",
    "tsr0_support1_pressure_mpa",  # setting (base) pressures
    "tsr0_support2_pressure_mpa",
    "tsr1_support1_pressure_mpa",
    "tsr1_support2_pressure_mpa",
    "left_cut_rel_m",  # neighbour section's cut depth - own (0 at a face end)
    "right_cut_rel_m",
    "left_conveyor_rel_m",  # neighbour's conveyor offset - own
    "right_conveyor_rel_m",
    "left_group_busy",
    "right_group_busy",
    "next_friction_margin",  # the ready task's predicted margin (holding / needed - 1)
    "next_force_ratio",  # ... and its peak cylinder force / limit (0: no cylinder)
    "time_fraction",  # sim time / horizon
    "face_advance_webs",  # mean support 2 advance / web depth
    "open_roof_fraction",  # unsupported roof area / what the ground at the cutter allows
    "cycles_done",
)
OBS_SIZE = len(OBS_FIELDS)
#: Margins are clipped to this: "no friction limit" reads as MARGIN_CAP.
MARGIN_CAP = 10.0
#: Webs by which a section's cut, conveyor and supports may lie apart (a cut runs at most
#: one cycle ahead of its conveyor, and the conveyor one web ahead of support 1).
SPREAD_WEBS = 3.0
#: A peak cylinder force over its limit is reported up to this ratio.
FORCE_RATIO_CAP = 2.0


def face_advance_fast_m(sim: Simulation) -> float:
    """sim.face_advance_m without numpy's overhead on a short list (the env reads it
    every step); equal to it up to rounding in the last digit."""
    supports = sim.state.support_x_m
    return sum([x[1] for x in supports]) / len(supports)


def max_cycles_in(scenario: Scenario, layout: FaceLayout) -> float:
    """An upper bound on the webs cut in a run: the horizon over one pass's cutting time
    (the cutter cuts one section at a time), plus the pass under way."""
    cutter = scenario.robots.cutter
    pass_s = 60.0 * layout.face_length_m / cutter.cutting_speed_m_per_min
    return float(math.floor(scenario.run.hours * 3600.0 / pass_s) + 1)


def obs_bounds(scenario: Scenario, layout: FaceLayout) -> tuple[np.ndarray, np.ndarray]:
    """The (low, high) of every OBS_FIELDS entry, from the scenario: lengths within
    SPREAD_WEBS webs, pressures up to p_max, times up to the horizon."""
    web = scenario.face.web_depth_m
    spread = SPREAD_WEBS * web
    p_max_mpa = derived.p_max_pa(scenario) / 1e6
    hours = scenario.run.hours
    cycles = max_cycles_in(scenario, layout)
    low = np.zeros(OBS_SIZE, np.float32)
    high = np.ones(OBS_SIZE, np.float32)
    high[6] = hours
    low[10:16] = -spread
    high[10:16] = spread
    high[16:20] = p_max_mpa
    low[20:24] = -spread
    high[20:24] = spread
    low[26] = -1.0
    high[26] = MARGIN_CAP
    high[27] = FORCE_RATIO_CAP
    high[29] = cycles
    high[30] = 2.0  # the roof gate holds the open strips near the limit
    high[31] = cycles
    return low, high


class Observer:
    """Builds every agent's observation and the global state from a Simulation.

    The observation matrix is one gather from a flat vector of the face's quantities
    (``_quantities``, laid out by ``_Slots``): entry (i, f) is ``x[plus] - x[minus]``,
    with the index pairs of each agent and field fixed at construction (the cutter's,
    which follow its section, once per section).
    """

    def __init__(self, sim: Simulation, agents: list[str], horizon_s: float) -> None:
        if list(sim.busy_until) != agents:  # busy times are read in the robots' order
            raise ValueError("agents: expected the simulation's robots, in its order")
        lay = sim.layout
        self.sim = sim
        self.agents = agents
        self.horizon_s = horizon_s
        self.n = lay.n_sections
        self.web_m = lay.web_depth_m
        self.face_m = lay.face_length_m
        self.kinds = [agent_kind(a) for a in agents]
        self.sections = np.zeros(len(agents), np.intp)
        for i, (agent, kind) in enumerate(zip(agents, self.kinds, strict=True)):
            if kind in ("group", "platform"):
                self.sections[i] = int(agent.rsplit("_", 1)[1])
            elif agent == "end_support_right":
                self.sections[i] = self.n - 1
        positions = (lay.section_y_centre_m / self.face_m)[self.sections]
        positions[agents.index("end_support_left")] = 0.0
        positions[agents.index("end_support_right")] = 1.0
        self.cutter_row = agents.index("cutter")
        self.group_rows = [agents.index(group_id(s)) for s in range(self.n)]
        self.slots = _Slots(self.n, len(agents))
        #: The quantities that never change: zero, one and each agent's position.
        self.constants = [0.0, 1.0, *positions.tolist()]
        self.constants[self.slots.position + self.cutter_row] = 0.0  # read as cutter_y
        self.gather = [self._gather(s) for s in range(self.n)]  # by the cutter's section
        #: Each section model's push outcome, by whether the section's pan joint holds
        #: (a push's force and margin hang on nothing else).
        self.pushes: dict[tuple[int, bool], Outcome] = {}
        self.low, self.high = obs_bounds(sim.scenario, lay)
        self.n_crews = len(sim.subsystems.crews)
        self.state_low, self.state_high = self._state_bounds()
        # The differences are clipped in float64 to the float32 bounds (which float64
        # holds exactly), then rounded: the same as rounding first, as rounding keeps order.
        self._obs = np.empty((len(agents), OBS_SIZE))
        self._low_rows = np.tile(self.low.astype(float), (len(agents), 1))
        self._high_rows = np.tile(self.high.astype(float), (len(agents), 1))
        self._x = np.zeros(self.slots.size)
        self._x[: self.slots.cut] = self.constants
        m = len(agents)
        self._no_ready = np.array([0.0] * 3 * m + [MARGIN_CAP] * m + [0.0] * m)
        #: The face's per-section quantities as ``_x`` holds them: (cut depths, conveyor
        #: offsets, supports' advances, setting pressures), copies of the state's lists.
        self._written: tuple[list, list, list, list] = ([], [], [], [])

    def attach(self, sim: Simulation) -> None:
        """Observe ``sim``, a new episode of the same scenario (seed aside)."""
        self.sim = sim
        self.pushes = {}

    def _gather(self, cutter_section: int) -> np.ndarray:
        """The (2, n_agents, OBS_SIZE) indices into the quantity vector: plus, minus."""
        x = self.slots
        kind_col = {"cutter": 0, "group": 1, "platform": 2, "end_support": 3}
        plus = np.zeros((len(self.agents), OBS_SIZE), np.intp)  # slot 0 holds 0.0
        minus = np.zeros_like(plus)
        for i, kind in enumerate(self.kinds):
            s = cutter_section if i == self.cutter_row else int(self.sections[i])
            left, right = max(s - 1, 0), min(s + 1, self.n - 1)
            row = plus[i]
            row[kind_col[kind]] = x.one
            row[4] = x.position + i if i != self.cutter_row else x.cutter_y
            row[5], row[6] = x.busy + i, x.busy_h + i
            row[7], row[8], row[9] = x.has + i, x.legal + i, x.gated + i
            row[10], minus[i, 10] = x.cut + s, x.conveyor + s
            row[11], minus[i, 11] = x.conveyor + s, x.support_1_mean + s
            for k in range(4):
                row[12 + k], minus[i, 12 + k] = x.cut + s, x.supports + 4 * s + k
                row[16 + k] = x.pressures + 4 * s + k
            row[20], minus[i, 20] = x.cut + left, x.cut + s
            row[21], minus[i, 21] = x.cut + right, x.cut + s
            row[22], minus[i, 22] = x.conveyor + left, x.conveyor + s
            row[23], minus[i, 23] = x.conveyor + right, x.conveyor + s
            if s > 0:
                row[24] = x.busy + self.group_rows[left]
            if s < self.n - 1:
                row[25] = x.busy + self.group_rows[right]
            row[26], row[27] = x.margin + i, x.force + i
            row[28:32] = range(x.progress, x.progress + 4)
        return np.stack([plus, minus])

    def _outcome(self, task: Task) -> Outcome | None:
        """The outcome the gates predict for ``task`` now: its section's ground model,
        setpoint and believed friction (a detected fault lowers it), and for a push
        whether the section's pan joint holds."""
        sim = self.sim
        s = task.section
        if task.kind is ADVANCE:
            tsr = sim.layout.tsrs_of_section(s)[task.tsr]
            moving = task.support
            stationary_pa = sim.state.setting_pressure_pa[tsr][2 - moving]
            return predictor_of(sim, s).advance_at(
                moving,
                sim.setpoints_by_section[s][moving - 1],
                stationary_pa,
                sim.believed_friction[s],
            )
        if task.kind is PUSH:
            predictor = predictor_of(sim, s)
            key = (id(predictor), sim.state.pan_joint_ok[s])
            push = self.pushes.get(key)
            if push is None:
                push = self.pushes[key] = predictor.push_outcome(task, sim.state)
            return push
        if task.kind is PULL:
            return predictor_of(sim, s).pull_outcome(sim.believed_friction[s])
        return None

    def _ready_fields(self, x: np.ndarray, ready: list[tuple[Task, str | None] | None]) -> None:
        """Write has, legal, gated, margin and force of every agent's first ready task
        into the quantity vector ``x``."""
        slots = self.slots
        x[slots.has :] = self._no_ready
        for i, entry in enumerate(ready):
            if entry is None:
                continue
            task, reason = entry
            x[slots.has + i] = 1.0
            if reason is None:
                x[slots.legal + i] = 1.0
            elif not reason.startswith("busy:"):
                x[slots.gated + i] = 1.0
            outcome = self._outcome(task)
            if outcome is not None:
                x[slots.margin + i] = min(outcome.friction_margin, MARGIN_CAP)
                if math.isfinite(outcome.force_limit_n):
                    x[slots.force + i] = outcome.force_peak_n / outcome.force_limit_n

    def _write_face(self, x: np.ndarray) -> None:
        """Write the per-section quantities into ``x`` where they differ from what it
        holds: a step changes one or two of them (a cut, a push or a drive ended)."""
        st = self.sim.state
        slots = self.slots
        cut, conveyor, supports, pressures = self._written
        if st.cut_depth_m != cut:
            cut[:] = st.cut_depth_m
            x[slots.cut : slots.conveyor] = cut
        if st.conveyor_offset_m != conveyor:
            conveyor[:] = st.conveyor_offset_m
            x[slots.conveyor : slots.supports] = conveyor
        if st.support_x_m != supports:
            supports[:] = [pair.copy() for pair in st.support_x_m]
            x[slots.supports : slots.support_1_mean] = list(itertools.chain(*supports))
            x[slots.support_1_mean : slots.pressures] = [
                0.5 * (a[0] + b[0]) for a, b in zip(supports[::2], supports[1::2], strict=True)
            ]
        if st.setting_pressure_pa != pressures:
            pressures[:] = [pair.copy() for pair in st.setting_pressure_pa]
            x[slots.pressures : slots.busy_left] = [p / 1e6 for p in itertools.chain(*pressures)]

    def _quantities(self, ready: list[tuple[Task, str | None] | None]) -> np.ndarray:
        """The flat vector the observations are gathered from (layout in _Slots)."""
        sim = self.sim
        slots = self.slots
        x = self._x
        self._write_face(x)
        t = sim.t
        left = [until - t for until in sim.busy_until.values()]
        x[slots.busy_left : slots.has] = np.fromiter(
            itertools.chain(
                left,
                (sim.state.cutter_y_m / self.face_m,),
                self._progress_values(),
                [1.0 if dt > 1e-9 else 0.0 for dt in left],
                [dt / 3600.0 for dt in left],
            ),
            float,
            slots.has - slots.busy_left,
        )
        self._ready_fields(x, ready)
        return x

    def observations(self, ready: list[tuple[Task, str | None] | None]) -> np.ndarray:
        """The (n_agents, OBS_SIZE) observation matrix; ``ready[i]`` is agent i's first
        ready task and its gate reason (None when met), or None."""
        x = self._quantities(ready)
        plus, minus = x.take(self.gather[self._cutter_section()])
        obs = np.subtract(plus, minus, out=self._obs)
        np.maximum(obs, self._low_rows, out=obs)
        np.minimum(obs, self._high_rows, out=obs)
        return obs.astype(np.float32)

    def _progress_values(self) -> tuple[float, float, float, int]:
        sim = self.sim
        return (
            sim.t / self.horizon_s,
            face_advance_fast_m(sim) / self.web_m,
            sim.exposure.area_m2 / self._limit_m2(),
            len(sim.cycle_end_s),
        )

    def _cutter_section(self) -> int:
        """The section the cutter is cutting, or the one it stands at."""
        st = self.sim.state
        if st.cutter_section >= 0:
            return st.cutter_section
        return min(int(st.cutter_y_m // self.sim.layout.section_width_m), self.n - 1)

    def _limit_m2(self) -> float:
        """The cut roof area the ground at the cutter may leave open (a zone's span)."""
        return max_unsupported_m(self.sim, self._cutter_section()) * self.web_m

    def _progress(self) -> np.ndarray:
        return np.array(self._progress_values(), np.float32)

    def state_size(self) -> int:
        """Length of the global state vector."""
        return 10 * self.n + 4 * len(self.agents) + 2 + 4 + self.n_crews

    def _state_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The (low, high) of the state vector, in the layout of ``state``."""
        spread = SPREAD_WEBS * self.web_m
        n, n_agents = self.n, len(self.agents)
        parts = [
            (np.full(6 * n, -spread), np.full(6 * n, spread)),
            (np.zeros(4 * n), np.full(4 * n, self.high[16])),
            (np.zeros(n_agents), np.full(n_agents, self.high[6])),
            (np.array([0.0, -1.0]), np.array([1.0, self.n - 1.0])),
            (self.low[28:32], self.high[28:32]),
            (np.zeros(3 * n_agents), np.ones(3 * n_agents)),
            (np.zeros(self.n_crews), np.ones(self.n_crews)),
        ]
        low = np.concatenate([p[0] for p in parts]).astype(np.float32)
        high = np.concatenate([p[1] for p in parts]).astype(np.float32)
        return low, high

    def state(self) -> np.ndarray:
        """The global state: per section (cut depth, conveyor offset, then the four
        supports' lag behind the cut, all relative to the face advance, in m), then
        pressures in MPa per section (four), each robot's remaining busy time (h, in
        agent order), the cutter's y over the face length and section being cut (-1 for
        none), the four progress fields of the observation, then per agent (in agent
        order) whether it has a ready task, whether that task is legal and whether a gate
        holds it (as of the last observations), and each bolting crew's place: the
        section it last bolted over the last section's index (0 to 1)."""
        sim = self.sim
        st = sim.state
        slots, m = self.slots, len(self.agents)
        adv = face_advance_fast_m(sim)
        cut = np.asarray(st.cut_depth_m)
        sup = np.asarray(st.support_x_m).reshape(self.n, 4)
        parts = [
            cut - adv,
            np.asarray(st.conveyor_offset_m) - adv,
            (cut[:, None] - sup).ravel(),
            (np.asarray(st.setting_pressure_pa) / 1e6).ravel(),
            np.array([max(sim.busy_until[a] - sim.t, 0.0) / 3600.0 for a in self.agents]),
            np.array([st.cutter_y_m / self.face_m, st.cutter_section]),
            self._progress(),
            self._x[slots.has : slots.has + 3 * m],
            np.array(list(sim.subsystems.crew_section.values()), float) / max(self.n - 1, 1),
        ]
        state = np.concatenate(parts).astype(np.float32)
        return np.clip(state, self.state_low, self.state_high)


class _Slots:
    """Where each quantity of Observer._quantities starts in its flat vector: the
    constants (0.0, 1.0, the agents' positions); per section cut depth, conveyor
    offset, the four supports' advance, support 1's mean advance and the four pressures
    (MPa); per agent the time left busy; the cutter's y and the four progress fields;
    per agent busy (0/1) and busy hours, and its first ready task's has, legal, gated,
    margin and force."""

    def __init__(self, n_sections: int, n_agents: int) -> None:
        n, m = n_sections, n_agents
        self.one = 1
        self.position = 2
        self.cut = self.position + m
        self.conveyor = self.cut + n
        self.supports = self.conveyor + n
        self.support_1_mean = self.supports + 4 * n
        self.pressures = self.support_1_mean + n
        self.busy_left = self.pressures + 4 * n
        self.cutter_y = self.busy_left + m
        self.progress = self.cutter_y + 1
        self.busy = self.progress + 4
        self.busy_h = self.busy + m
        self.has = self.busy_h + m
        self.legal, self.gated = self.has + m, self.has + 2 * m
        self.margin, self.force = self.has + 3 * m, self.has + 4 * m
        self.size = self.has + 5 * m

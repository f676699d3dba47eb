"""The env's legal commands: which command each agent may give now, and applying them.

A mixin of FaceParallelEnv (facesim.env.face_env), which holds the attributes it reads
and fills: ``sim``, ``offers``, ``_setpoints``, ``_ready``, ``_first_ready``,
``_alternative``, ``_masks`` and the agents' tables. Every ready task is gated once per
decision point (the observations read those gates too); a drive is offered at each
setting-pressure level its window allows, a push whole or half, a bolt with the nearest
or the farthest free crew.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from facesim.env.commands import (
    ACTIONS,
    BOLT_FAR,
    LEVEL_FRACTION,
    LEVELS,
    PUSH_HALF,
    SET_LEVEL,
    action_of,
    agent_of,
    level_of,
)
from facesim.plan.tasks import Task, TaskKind

if TYPE_CHECKING:
    from facesim.sim import Simulation

#: The gates a drive's setting pressure decides; a drive held by another is held at
#: every level.
PRESSURE_GATES = frozenset({"pressure_window", "stationary_friction_margin", "cylinder_limit"})
#: The gates a push's stroke decides: a half push may fit where the whole pass does not.
STROKE_GATES = frozenset({"sbend_articulation", "uncut_ground"})
#: Per task kind, the gates one of its command's parameters decides: a task they hold
#: may still be legal at another parameter (a drive at another level, a half push).
PARAMETER_GATES = {TaskKind.ADVANCE: PRESSURE_GATES, TaskKind.PUSH: STROKE_GATES}
#: The offers of an agent that has no legal command (one shared, read-only mapping).
NO_OFFERS: Mapping[int, Task] = MappingProxyType({})
#: The keyword of Simulation.gate/start that takes a command's parameter, by task kind.
PARAMETER = {TaskKind.PUSH: "stroke_m", TaskKind.BOLT: "crew"}
ADVANCE, PUSH, BOLT = TaskKind.ADVANCE, TaskKind.PUSH, TaskKind.BOLT


class CommandOffers:
    """The legal commands of the env's agents (a mixin of FaceParallelEnv)."""

    sim: Simulation
    offers: dict[str, Mapping[int, Task]]
    _setpoints: dict[tuple[str, int], float | str | None]
    _ready: list[tuple[Task, str | None]]
    _alternative: tuple[str, int, Task] | None
    _masks: np.ndarray
    _wait_only: np.ndarray
    _other_levels: list[int]
    _agent_rows: dict[Task, tuple[str, int, int]]
    _first_ready: list[tuple[Task, str | None] | None]
    _row: dict[str, int]
    _permitted: dict[str, frozenset[int]]
    agent_of_robot: dict[str, str]
    possible_agents: list[str]
    horizon_s: float
    max_wait_s: float
    deadlock: str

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
            if not sim.table.running and sim.next_event_s() == math.inf:
                # Nothing runs, nothing is due and every command is held: the face stays
                # as it is for the rest of the shift (charged in this step's terms).
                self.deadlock = ", ".join(f"{t.id}: {why}" for t, why in self._ready)
            sim.advance(self.horizon_s)
        self._ready = []
        self._first_ready = [None] * len(self.possible_agents)
        self.offers = dict.fromkeys(self.possible_agents, NO_OFFERS)
        self._setpoints = {}
        self._alternative = None
        np.copyto(self._masks, self._wait_only)

    def _why_invalid(self, agent: str, index: int) -> str:
        if not 0 <= index < len(ACTIONS):
            return f"out_of_range:{index}"
        if index not in self._permitted[agent]:
            return f"not_this_agents_command:{ACTIONS[index]}"
        level = level_of(index)
        for task, reason in self._ready:
            if self._agent_of_task(task) != agent:
                continue
            if index == BOLT_FAR and task.kind is BOLT:
                return reason or "no_farther_free_crew"
            if index == PUSH_HALF and task.kind is PUSH:
                if self.sim.pass_pushed_m[task.section] > 0.0:
                    return "pass_already_halved"
                return self.sim.gate(task, stroke_m=self._half_pass_m()) or "unknown"
            if action_of(task, SET_LEVEL if level is None else level) == index:
                if level is not None and level != SET_LEVEL and reason in PRESSURE_GATES:
                    reason = self.sim.gate(task, self._level_pa(task, level))
                return reason or "unknown"
        return f"no_ready_task:{ACTIONS[index]}"

    def _farther_crew(self, task: Task) -> str | None:
        """The free bolting crew farthest from ``task``'s platform, where it is farther
        than the nearest free one (which ``bolt`` takes), else None."""
        free = self.sim.free_crews()
        if len(free) < 2:
            return None
        at = self.sim.subsystems.crew_section
        far = max(free, key=lambda c: abs(at[c] - task.section))
        near = min(free, key=lambda c: abs(at[c] - task.section))
        return far if abs(at[far] - task.section) > abs(at[near] - task.section) else None

    def _half_pass_m(self) -> float:
        return self.sim.predictor.push_stroke_m() / 2

    def _level_pa(self, task: Task, level: int) -> float:
        """The setting pressure of a drive at a "low" or "high" level of its window."""
        low, upper = self.sim.drive_window_pa(task)
        return low + LEVEL_FRACTION[LEVELS[level]] * (upper - low)

    def _agent_of_task(self, task: Task) -> str:
        return self.agent_of_robot[agent_of(task)]

    def _apply(self, chosen: dict[Task, tuple[str, float | str | None]]) -> dict[str, str]:
        """Start the chosen tasks and note the held ones, in the scheduler's priority
        order, so that the scheduler's choices reproduce scheduler_policy exactly."""
        sim = self.sim
        preempted: dict[str, str] = {}
        # The pass's other way changes its graph: the first task of the way the cutter did
        # not take leaves the ready tasks. Without it, every offered task is still ready.
        switched = self._alternative is not None and self._alternative[2] in chosen
        if switched:
            sim.start(self._alternative[2])
        started = switched  # until a task starts, the gates read as _offer found them
        for task, offered in self._ready:
            if switched and not sim.is_ready(task):
                continue
            pick = chosen.get(task)
            if pick is None:
                reason = sim.gate(task) if started else offered
                if reason is not None:
                    sim.note_blocked(task, reason)
                continue
            agent, value = pick
            param = {PARAMETER.get(task.kind, "setpoint_pa"): value}
            reason = sim.gate(task, **param) if started or value is not None else offered
            if reason is not None:
                sim.note_blocked(task, reason)
                preempted[agent] = reason
            else:
                sim.start_gated(task, **param)  # gated just now, at this instant
                started = True
        return preempted

    def _offer(self) -> bool:
        """Gate every ready task; fill the offers, the masks and each agent's first ready
        task. True when some command is legal."""
        sim = self.sim
        gate = sim.gate
        self._ready = ready = [(task, gate(task)) for task in sim.ready_tasks()]
        offers: dict[str, Mapping[int, Task]] = dict.fromkeys(self.possible_agents, NO_OFFERS)
        setpoints: dict[tuple[str, int], float | str | None] = {}
        self._first_ready = first = [None] * len(self.possible_agents)
        masks = self._masks
        np.copyto(masks, self._wait_only)
        for entry in ready:
            task, reason = entry
            agent, row, action = self._agent_row(task)
            if first[row] is None:
                first[row] = entry
            if reason is not None and reason not in PARAMETER_GATES.get(task.kind, ()):
                continue
            legal = self._commands(task, action, reason)
            if not legal:
                continue
            own = offers[agent]
            if own is NO_OFFERS:
                own = offers[agent] = {}
            for index, value in legal:
                if index not in own:
                    own[index] = task
                    setpoints[agent, index] = value
                    masks[row, index] = 1
        self._alternative = None
        other = sim.pass_alternative()
        if other is not None:
            agent, row, index = self._agent_row(other)
            if index not in offers[agent] and gate(other) is None:
                offers[agent] = {**offers[agent], index: other}
                setpoints[agent, index] = None
                masks[row, index] = 1
                self._alternative = (agent, index, other)
        self.offers = offers
        self._setpoints = setpoints
        return bool(setpoints)

    def _commands(
        self, task: Task, action: int, reason: str | None
    ) -> list[tuple[int, float | str | None]]:
        """The legal commands of ready ``task`` (whose gate at its default parameter gave
        ``reason``), as (action index, parameter), the default first."""
        sim = self.sim
        legal: list[tuple[int, float | str | None]] = [] if reason is not None else [(action, None)]
        kind = task.kind
        if kind is ADVANCE:
            low, upper = sim.drive_window_pa(task)
            for level in self._other_levels:
                pressure = low + LEVEL_FRACTION[LEVELS[level]] * (upper - low)
                if sim.gate(task, pressure) is None:
                    legal.append((action + level - SET_LEVEL, pressure))
        elif kind is PUSH:
            if not sim.pass_pushed_m[task.section]:
                half = self._half_pass_m()
                if sim.gate(task, stroke_m=half) is None:
                    legal.append((PUSH_HALF, half))
        elif kind is BOLT:
            far = self._farther_crew(task)
            if far is not None:
                legal.append((BOLT_FAR, far))
        return legal

    def _agent_row(self, task: Task) -> tuple[str, int, int]:
        """The agent that commands ``task``, its row in the masks and observations and
        the action that starts it (looked up once per task: the env asks at every
        event)."""
        found = self._agent_rows.get(task)
        if found is None:
            agent = self._agent_of_task(task)
            found = self._agent_rows[task] = (agent, self._row[agent], action_of(task))
        return found

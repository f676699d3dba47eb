"""The simulation: the clock, event skipping, gates, applying tasks, and step records.

A Simulation holds the face's state and a growing task graph (one cycle per web).
A policy (the built-in scheduler, or PettingZoo agents) starts ready tasks; the clock
then jumps to the next task completion. Nothing is stepped while nothing moves.
"""

from __future__ import annotations

import functools
import heapq
import itertools
import math
import os
from collections import Counter
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from facesim.faults import FaultManager
from facesim.invariants import check_invariants
from facesim.model import drive_force, drive_margin, pressure_window
from facesim.plan.executor import Executor, FaceState, FastExecutor, Outcome
from facesim.plan.subsystems import SCHEDULED_KINDS, Subsystems
from facesim.plan.tasks import (
    RIGHTWARDS,
    Task,
    TaskGraph,
    TaskKind,
    cross_cycle_edges,
    cycle_graph,
    default_direction,
    end_zone_section,
    pass_choice_allowed,
    pass_order,
)
from facesim.records import ChainTrack, Event, ExposureTrack, RecordTotals, TaskRecord
from facesim.roster import Roster
from facesim.scenario.layout import FaceLayout, robot_ids, sbend_min_length_m
from facesim.scenario.schema import RobotDelay, Scenario
from facesim.usage import DelayWindow, TimeUsage

#: Safety factor below which a stationary part's friction margin refuses a move.
MIN_FRICTION_MARGIN = 0.0
#: A move whose peak reaches this share of its cylinder limit has met the relief valve.
RELIEF_FRACTION = 0.999


class Simulation:
    """The face, its task graph and its clock.

    Args:
        scenario: the validated scenario.
        executor: how tasks execute (default: the closed-form ``fast`` executor).
        seed: overrides the scenario's run seed.
        debug: check the invariants after every event (default: ``FACESIM_DEBUG``).
        keep_history: keep every step record and event (Rerun, the env, tests need
            them); long runs and sweeps may keep only the last finished cycle's.
        predictor: the gates' fast model of an earlier Simulation of this scenario (its
            run table aside), whose layout and caches a new episode can share.
    """

    def __init__(
        self,
        scenario: Scenario,
        executor: Executor | None = None,
        seed: int | None = None,
        debug: bool | None = None,
        keep_history: bool = True,
        predictor: FastExecutor | None = None,
    ) -> None:
        self.scenario = scenario
        # The model, for the gates.
        self.predictor = predictor or FastExecutor(scenario, FaceLayout.from_scenario(scenario))
        self.layout = self.predictor.layout
        # Each section's two TSR indices (the gates and task ends ask at every event).
        self._tsrs = [self.layout.tsrs_of_section(s) for s in range(self.layout.n_sections)]
        self.executor = executor or self.predictor
        self.rng = np.random.default_rng(scenario.run.seed if seed is None else seed)
        self.t = 0.0
        lay = self.layout
        n_tsr = lay.n_tsrs
        p12, p22 = self.predictor.setpoints_pa
        self.setpoints_pa = (p12, p22)
        self.stable_pa = scenario.robots.tsr.drive.stable_pressure_pa
        self.p_min_pa = self.predictor.p_min_pa
        self.p_max_pa = self.predictor.p_max_pa
        self.state = FaceState(
            cut_depth_m=[0.0] * lay.n_sections,
            conveyor_offset_m=[0.0] * lay.n_sections,
            support_x_m=[[0.0, 0.0] for _ in range(n_tsr)],
            setting_pressure_pa=[[self.stable_pa, self.stable_pa] for _ in range(n_tsr)],
            cutter_y_m=0.0,
            cutter_section=-1,
            first_cut_of_pass=True,
            cylinder_factor=[1.0] * n_tsr,
            friction_factor=[1.0] * lay.n_sections,
            pan_joint_ok=[True] * lay.n_sections,
            push_stroke_m=[self.predictor.push_stroke_m()] * lay.n_sections,
        )
        #: Per section, how much of its current push pass a first half push has pushed.
        self.pass_pushed_m = [0.0] * lay.n_sections
        # Per section, the other sections' TSRs whose pans its push's S-bend may lay (the
        # physics push window: one full-web S-bend and two pans either side).
        window = lay.sbend_min_pans + 2
        self._bend_tsrs = [
            [
                j
                for j in range(n_tsr)
                if int(lay.tsr_section[j]) != s
                and abs(lay.tsr_pan[list(lay.tsrs_of_section(s))] - lay.tsr_pan[j]).min() <= window
            ]
            for s in range(lay.n_sections)
        ]
        # What the gates believe, per section; faults and their detection change these.
        self.setpoints_by_section = [(p12, p22)] * lay.n_sections
        self.stable_by_section = [self.stable_pa] * lay.n_sections
        self.p_max_by_section = [self.p_max_pa] * lay.n_sections
        self.believed_friction = [1.0] * lay.n_sections
        self.halted_sections: set[int] = set()
        self.debug = debug if debug is not None else bool(os.environ.get("FACESIM_DEBUG"))
        self.subsystems = Subsystems(scenario, lay)
        self.robots = robot_ids(lay)  # the policy's robots (the env's agents)
        # The scheduled actors (bolting crews, the filler) come after them.
        self.busy_until = dict.fromkeys(self.robots, 0.0)
        self.busy_s = dict.fromkeys(self.robots, 0.0)
        # When each robot and scheduled actor last ended a task.
        self._free_since = dict.fromkeys(self.robots + self.subsystems.actor_ids, 0.0)
        self._setpoint_of: dict[Task, float] = {}  # each running drive's setpoint, Pa
        self.actor_busy_until = dict.fromkeys(self.subsystems.actor_ids, 0.0)
        self.actor_busy_s = dict.fromkeys(self.subsystems.actor_ids, 0.0)
        self.running: dict[Task, tuple[float, float, Outcome, float]] = {}
        self._robots_of: dict[Task, tuple[str, ...]] = {}  # with a bolt's crew
        self.graph = TaskGraph()
        self.done: set[Task] = set()
        self.ready_since: dict[Task, float] = {}
        self.blocked: dict[Task, str] = {}
        self.records: list[TaskRecord] = []
        self.totals = RecordTotals(dict.fromkeys(self.robots + self.subsystems.actor_ids, 0.0))
        self.chain = ChainTrack()
        self.keep_history = keep_history
        self.events: list[Event] = []
        self.refusals: Counter[str] = Counter()
        self.cycle_end_s: list[float] = []
        self.pass_start_s: list[float] = []  # when each cycle's first cut started
        self.released_cycles = 0
        #: Each released pass's direction (RIGHTWARDS or LEFTWARDS), by cycle.
        self.pass_directions: list[int] = []
        self._remaining: Counter[int] = Counter()
        self._heap: list[tuple[float, int, Task | Callable[[], None]]] = []
        self._task_end: dict[Task, float] = {}
        self._waited: dict[Task, str] = {}
        self._counter = itertools.count()
        self.exposure = ExposureTrack(lay.tsr_width_m * scenario.face.web_depth_m)
        self._web = scenario.face.web_depth_m
        self.faults = FaultManager(self)
        days = scenario.run.days
        self.roster = Roster(scenario.roster, days) if days > 0 else None
        self.usage = TimeUsage(self.robots + self.subsystems.actor_ids, self.roster)
        self.delay_windows: dict[Task, list[DelayWindow]] = {}
        #: (task, start_s, end_s, kind) of every finished task's delays, with keep_history.
        self.delay_history: list[tuple[Task, float, float, str]] = []
        #: (t_s, face advance in m) at each roster window's start, for per-shift KPIs.
        self.advance_marks: list[tuple[float, float]] = []
        if self.roster is not None:
            self.schedule(0.0, self._roster_boundary)
        self._release_cycle()

    def _roster_boundary(self) -> None:
        """A roster window starts: mark the face advance and put the next start on the heap."""
        self.advance_marks.append((self.t, face_advance_m(self)))
        following = self.roster.next_start_s(self.t)
        if following is not None:
            self.schedule(following, self._roster_boundary)

    # -- task graph ---------------------------------------------------------------
    def _release_cycle(self, direction: int | None = None) -> None:
        """Add the next cycle's tasks, linked to the earlier cycles' (``cross_cycle_edges``);
        its pass runs in ``direction`` (None: the strategy's)."""
        k = self.released_cycles
        if direction is None:
            previous = self.pass_directions[-1] if self.pass_directions else None
            direction = default_direction(self.scenario, k, previous)
        self.pass_directions.append(direction)
        g = cycle_graph(self.layout, self.scenario, k, self.pass_directions)
        roots = self.graph.add_cycle(g)
        # A cycle is done when its web is cut, supported and bolted; the filler trails it.
        self._remaining[k] = sum(tk.kind not in SCHEDULED_KINDS for tk in g.nodes)
        flit_before = k > 0 and Task(k - 1, TaskKind.FLIT) in self.graph
        edges = cross_cycle_edges(self.layout, self.scenario, k, self.pass_directions, flit_before)
        for before, after in edges:
            # A task no longer in the graph belongs to a cycle pruned as done.
            if before in self.graph and before not in self.done:
                self.graph.add_edge(before, after)
        self.released_cycles += 1
        for task in roots:  # the others wait on this cycle's tasks, none of them done
            self._maybe_ready(task)

    def pass_alternative(self) -> Task | None:
        """The first task of the other way to start the next pass, while the cutter may
        still choose it and its predecessors are done, else None.

        Between the last cut of a pass and the start of the next, the cutter stands at
        one end of the face. The strategy's way (``default_direction``) either cuts away
        from that end or flits to the other end first; the alternative is the other of
        the two: a reverse pass from where the cutter stands (a cut of the end section
        there, once its conveyor is pushed and its end support moved, as for any first
        cut), or a flit that starts the pass from the far end. ``paper`` fixes its way.
        """
        k = self.released_cycles - 1
        if k < 1 or len(self.pass_start_s) > k or not pass_choice_allowed(self.scenario):
            return None
        flit = Task(k - 1, TaskKind.FLIT)
        if flit not in self.graph:
            return flit
        if flit in self.running or flit in self.done:
            return None
        n = self.layout.n_sections
        here = pass_order(n, self.pass_directions[k - 1])[-1]
        passes = max(1, self.scenario.strategy.partial_pushes)
        side = "left" if here == end_zone_section(n, "left") else "right"
        needs = (
            Task(k - 1, TaskKind.PUSH, here, passno=passes - 1),
            Task(k - 1, TaskKind.END_SUPPORT, side=side),
        )
        if all(t in self.done or t not in self.graph for t in needs):
            return Task(k, TaskKind.CUT, here)
        return None

    def _switch_pass(self) -> None:
        """Start the next pass the other way (``pass_alternative``): rebuild its cycle's
        graph in the other direction and add or drop the flit before it. Nothing of that
        cycle has started (every task of it follows one of its cuts)."""
        k = self.released_cycles - 1
        old = [tk for tk in self.graph.rank if tk.cycle == k]
        self.graph.remove(old)
        for tk in old:
            self.ready_since.pop(tk, None)
            self.blocked.pop(tk, None)
        del self._remaining[k]
        flit = Task(k - 1, TaskKind.FLIT)
        if flit in self.graph:
            self.graph.remove([flit])
            self.ready_since.pop(flit, None)
            self.blocked.pop(flit, None)
            self._count_done(flit)
        else:
            last = pass_order(self.layout.n_sections, self.pass_directions[k - 1])[-1]
            self.graph.add_task(flit, rank=self.layout.n_sections)
            self.graph.add_edge(Task(k - 1, TaskKind.CUT, last), flit)
            self._remaining[k - 1] += 1
            self.ready_since[flit] = self.t
        direction = -self.pass_directions.pop()
        self.released_cycles = k
        self._release_cycle(direction)

    def _maybe_ready(self, task: Task) -> None:
        if task in self.done or task in self.running or task in self.ready_since:
            return
        if self.done.issuperset(self.graph.predecessors[task]):
            self.ready_since[task] = self.t

    def ready_tasks(self) -> list[Task]:
        """Tasks whose predecessors are done and that have not started, in priority order;
        the scheduled actors' tasks are the simulation's own and not among them."""
        return sorted(
            (tk for tk in self.ready_since if tk.kind not in SCHEDULED_KINDS),
            key=self.graph.priority.__getitem__,
        )

    def _dispatch_scheduled(self) -> None:
        """Start the scheduled actors' ready tasks (the filler's fills) whose gates are met."""
        for task in [tk for tk in self.ready_since if tk.kind in SCHEDULED_KINDS]:
            if self.gate(task) is None:
                self.start(task)

    def free_crews(self) -> list[str]:
        """The bolting crews free now."""
        return [c for c in self.subsystems.crews if self.actor_busy_until[c] <= self.t + 1e-9]

    def _busy_tables(self, robot: str) -> tuple[dict[str, float], dict[str, float]]:
        """The busy-until and busy-time tables that hold ``robot``."""
        if robot in self.busy_until:
            return self.busy_until, self.busy_s
        return self.actor_busy_until, self.actor_busy_s

    # -- gates --------------------------------------------------------------------
    def gate(
        self,
        task: Task,
        setpoint_pa: float | None = None,
        stroke_m: float | None = None,
        crew: str | None = None,
    ) -> str | None:
        """Why ``task`` may not start now, or None when every gate is met. A drive is
        gated at ``setpoint_pa`` (None: its section's setpoint), a push at ``stroke_m``
        (None: the rest of its pass), a bolt with ``crew`` (None: the nearest free one)."""
        if self.roster is not None and not self.roster.producing(self.t):
            return f"roster:{self.roster.window_at(self.t).category}"
        now = self.t + 1e-9
        for r in task.robots:
            until = self.busy_until.get(r)
            if (self.actor_busy_until[r] if until is None else until) > now:
                return f"busy:{r}"
        kind = task.kind
        if kind is TaskKind.CUT:
            return self._gate_cut(task)
        if kind is TaskKind.PUSH:
            return self._gate_sbend(task, stroke_m)
        if kind is TaskKind.ADVANCE:
            return self._gate_advance(task, setpoint_pa)
        if kind is TaskKind.BOLT:
            free = self.free_crews()
            if not free:
                return "busy:bolting_crew"
            if crew is not None and crew not in free:
                return f"busy:{crew}"
        if kind is TaskKind.PULL and self.predictor.pull_outcome(
            self.believed_friction[task.section]
        ).friction_margin < (MIN_FRICTION_MARGIN):
            return "platform_pull_exceeds_group_friction"
        return None

    def _gate_cut(self, task: Task) -> str | None:
        if any(t.kind is TaskKind.ADVANCE and t.section == task.section for t in self.running):
            return "tsr_moving_in_section"
        limit = self.scenario.strategy.max_unsupported_length_m
        strips = len(self.exposure.open_since) + 2
        if strips * self.layout.tsr_width_m > limit + 1e-9:
            return "roof_unsupported"
        return None

    def _sbend_length_m(self, step_m: float) -> float:
        conv = self.scenario.robots.conveyor
        return _sbend_min_length_m(step_m, conv.pan_length_m, conv.max_articulation_deg)

    def push_rest_m(self, section: int) -> float:
        """What is left of ``section``'s current push pass, m: the whole pass, or its
        second half after a half push."""
        return self.predictor.push_stroke_m() - self.pass_pushed_m[section]

    def _gate_sbend(self, task: Task, stroke_m: float | None = None) -> str | None:
        """The conveyor may advance a section only into cut ground, the S-bend to each
        lower neighbour must fit on cut ground, or run out at a face end that is cut, and
        the push cylinders of the pans the bend lays must reach the new line."""
        st = self.state
        s = task.section
        stroke = self.push_rest_m(s) if stroke_m is None else stroke_m
        new = st.conveyor_offset_m[s] + stroke
        if new > st.cut_depth_m[s] + 1e-9:
            return "uncut_ground"
        n = self.layout.n_sections
        for direction in (1, -1):
            j = s + direction
            if not 0 <= j < n or st.conveyor_offset_m[j] >= new - 1e-9:
                continue
            need = self._sbend_length_m(round(new - st.conveyor_offset_m[j], 9))
            room = 0.0
            while 0 <= j < n and st.cut_depth_m[j] >= new - 1e-9:
                room += self.layout.section_width_m
                j += direction
            if not 0 <= j < n:
                continue  # the bend runs out over cut ground at the face end
            if room + 1e-9 < need:
                return "sbend_articulation"
        # A pan the bend lays ahead of its own line is pushed by its TSR's cylinder, which
        # reaches no further than its support 1 plus the stroke (its supports may still
        # be behind a push of their own).
        stroke_max = self.scenario.robots.conveyor.push_stroke_m
        tsr_section = self.layout.tsr_section
        for j in self._bend_tsrs[s]:
            if (
                st.conveyor_offset_m[tsr_section[j]] < new - 1e-9
                and st.support_x_m[j][0] + stroke_max < new - 1e-9
            ):
                return "sbend_beyond_push_stroke"
        return None

    def drive_window_pa(self, task: Task) -> tuple[float, float]:
        """The feasible setting-pressure window (low, upper) in Pa of a drive's moving
        part now: from Eq. 14's lower end (the roof keeps p_min) to the least of Eq. 14's
        upper end, the section's p_max, and the pressure at which the drive would need
        the cylinder's limit or the stationary part's whole static friction."""
        tsr = self._tsrs[task.section][task.tsr]
        stationary_pa = self.state.setting_pressure_pa[tsr][2 - task.support]
        return drive_window_pa(
            self.predictor,
            task.support,
            stationary_pa,
            self.p_max_by_section[task.section],
            self.believed_friction[task.section],
        )

    def _gate_advance(self, task: Task, setpoint_pa: float | None = None) -> str | None:
        if self.state.cutter_section == task.section:
            return "section_being_cut"
        s = task.section
        if s in self.halted_sections:
            return "no_pressure_window_on_soft_floor"
        tsr = self._tsrs[s][task.tsr]
        moving = task.support
        pressures = self.state.setting_pressure_pa[tsr]
        setpoint = self.setpoints_by_section[s][moving - 1] if setpoint_pa is None else setpoint_pa
        if not setpoint_in_window(
            self.predictor, moving, pressures[2 - moving], setpoint, self.p_max_by_section[s]
        ):
            return "pressure_window"
        predicted = self.predictor.advance_at(
            moving, setpoint, pressures[2 - moving], self.believed_friction[s]
        )
        if predicted.friction_margin < MIN_FRICTION_MARGIN:
            return "stationary_friction_margin"
        if predicted.stalled or predicted.force_peak_n > predicted.force_limit_n:
            return "cylinder_limit"  # a predicted stall reports its peak at the limit
        if moving == 1 and self.state.conveyor_offset_m[task.section] < (
            self.state.support_x_m[tsr][0] + self._web - 1e-9
        ):
            return "conveyor_not_pushed"
        if moving == 2:
            return self.subsystems.gate_advance(self.state.support_x_m[tsr][1])
        return None

    # -- running tasks ------------------------------------------------------------
    def start(
        self,
        task: Task,
        setpoint_pa: float | None = None,
        stroke_m: float | None = None,
        crew: str | None = None,
    ) -> None:
        """Start ``task`` now; a drive sets its moving part to ``setpoint_pa`` (None: its
        section's setpoint), a push moves its pans by ``stroke_m`` (None: the rest of its
        pass; a half pass leaves the other half for later), a bolt takes ``crew`` (None:
        the nearest free crew). Raises ValueError if it is not ready or a gate is
        unmet."""
        if task not in self.ready_since:
            if task != self.pass_alternative():
                raise ValueError(f"task {task.id} is not ready")
            if self.gate(task) is None:  # else the check below refuses it
                self._switch_pass()
        reason = self.gate(task, setpoint_pa, stroke_m, crew)
        if reason is not None:
            raise ValueError(f"task {task.id} refused: {reason}")
        self.start_gated(task, setpoint_pa, stroke_m, crew)

    def start_gated(
        self,
        task: Task,
        setpoint_pa: float | None = None,
        stroke_m: float | None = None,
        crew: str | None = None,
    ) -> None:
        """Start ready ``task`` whose gates ``gate(task, setpoint_pa, stroke_m, crew)`` has
        just found met, at this instant and with nothing started since (a policy that gates
        every ready task need not have them checked twice); ``start`` checks them itself."""
        if task.kind is TaskKind.PUSH:
            rest = self.push_rest_m(task.section)
            self.state.push_stroke_m[task.section] = rest if stroke_m is None else stroke_m
        if task.kind is TaskKind.ADVANCE:
            self._setpoint_of[task] = (
                self.setpoints_by_section[task.section][task.support - 1]
                if setpoint_pa is None
                else setpoint_pa
            )
        self._on_start(task)
        self.chain.start(task)
        if task.kind in SCHEDULED_KINDS:
            outcome = self.subsystems.execute(task)
        else:
            outcome = self.executor.execute(task, self.state)
        if task.kind is TaskKind.PUSH:
            outcome = replace(outcome, stroke_m=self.state.push_stroke_m[task.section])
        crews: list[str] = []  # only a bolt asks for a crew
        if task.kind is TaskKind.BOLT:
            crews = self.free_crews() if crew is None else [crew]
        outcome, crews = self.subsystems.on_start(task, outcome, self.t, crews)
        robots = self._robots_of[task] = task.robots + crews
        windows = self._draw_delays(task, outcome.duration_s)
        fault_s = sum(b - a for a, b, _ in windows)
        end = self.t + outcome.duration_s + fault_s
        self.delay_windows[task] = windows
        # A robot at work on another of its tasks is not waiting: a task's wait counts
        # from when its predecessors were done and its own robots were free.
        ready = max(self.ready_since.pop(task), *(self._free_since[r] for r in task.robots))
        waited = self.blocked.pop(task, "")
        self.running[task] = (ready, self.t, outcome, fault_s)
        for r in robots:
            until, busy_s = self._busy_tables(r)
            until[r] = end
            busy_s[r] += end - self.t
        self._task_end[task] = end
        heapq.heappush(self._heap, (end, next(self._counter), task))
        self._waited[task] = waited

    def in_flight(self) -> list[tuple[Task, float, float]]:
        """The running tasks as (task, start, end) in s; the end may lie past the clock."""
        return [(task, run[1], self._task_end[task]) for task, run in self.running.items()]

    def busy_time_s(self) -> dict[str, float]:
        """Each robot's and scheduled actor's busy time up to the clock: what running tasks
        have booked past it (a task's whole duration is booked when it starts) is left out."""
        busy = self.busy_s | self.actor_busy_s
        for task, _, end in self.in_flight():
            for robot in self._robots_of[task]:
                busy[robot] -= max(0.0, end - self.t)
        return busy

    def task_end_s(self, task: Task) -> float:
        """When running ``task`` is due to end, holds included."""
        return self._task_end[task]

    def schedule(self, at_s: float, action: Callable[[], None]) -> None:
        """Run ``action`` when the clock reaches ``at_s`` (a fault, a detection, a repair)."""
        heapq.heappush(self._heap, (max(at_s, self.t), next(self._counter), action))

    def hold_robot(self, robot: str, duration_s: float) -> None:
        """Stop ``robot`` for ``duration_s``: its running task, if any, ends that much later."""
        for task in self.running:
            if robot in self._robots_of[task]:
                end = self._task_end[task] + duration_s
                self._task_end[task] = end
                self.delay_windows[task].append((self.t, self.t + duration_s, "fault"))
                heapq.heappush(self._heap, (end, next(self._counter), task))
                for r in self._robots_of[task]:
                    until, busy_s = self._busy_tables(r)
                    busy_s[r] += duration_s
                    until[r] = max(until[r], end)
        until = self._busy_tables(robot)[0]
        until[robot] = max(until[robot], self.t + duration_s)

    def retry(self, task: Task) -> None:
        """Put a task whose move stalled back among the ready tasks."""
        self.ready_since[task] = self.t

    def log(self, level: str, robot: str, text: str) -> None:
        """Add a line to the event log."""
        self.events.append(Event(self.t, level, robot, text))

    def _draw_delays(self, task: Task, duration_s: float) -> list[DelayWindow]:
        """The random delays a task meets: a breakdown of its robot kind and, for a
        bolting row, waiting for supplies; as calendar windows from the task's start."""
        delays = self.scenario.delays
        if not delays.enabled or task.kind in SCHEDULED_KINDS:  # the filler has no delays
            return []
        kinds: list[tuple[str, str, RobotDelay]] = [
            ("breakdown", "delay", getattr(delays, task.robot_kind))
        ]
        if task.kind is TaskKind.BOLT:
            kinds.append(("supplies", "supplies", delays.supplies))
        drawn = []
        for kind, count_as, params in kinds:
            ttf = float(self.rng.exponential(params.mtbf_h * 3600.0))
            if ttf >= duration_s:
                continue
            repair = float(self.rng.exponential(params.mttr_h * 3600.0))
            self.faults.counts[count_as] += 1
            self.faults.downtime_s += repair
            drawn.append((ttf, repair, kind))
        if not drawn:
            return []
        windows: list[DelayWindow] = []
        lost = 0.0
        for ttf, repair, kind in sorted(drawn):
            at = self.t + ttf + lost
            windows.append((at, at + repair, kind))
            lost += repair
            text = (
                f"breakdown during {task.id}, repair {repair:.0f} s"
                if kind == "breakdown"
                else f"{task.id} waits {repair:.0f} s for bolts and supplies"
            )
            self.events.append(Event(at, "warning", task.robots[0], text))
        return windows

    def _on_start(self, task: Task) -> None:
        if task.kind is TaskKind.CUT:
            self.state.cutter_section = task.section
            if self.graph.rank[task] == 0:
                self.pass_start_s.append(self.t)
        elif task.kind is TaskKind.ADVANCE:
            tsr = self._tsrs[task.section][task.tsr]
            self.state.setting_pressure_pa[tsr][task.support - 1] = self._setpoint_of[task]

    def _on_end(self, task: Task, outcome: Outcome) -> None:
        st = self.state
        kind = task.kind
        if kind is TaskKind.CUT:
            st.cut_depth_m[task.section] += self._web
            st.cutter_section = -1
            st.first_cut_of_pass = False
            direction = self.pass_directions[task.cycle]
            lay = self.layout
            ends = lay.section_y_end_m if direction == RIGHTWARDS else lay.section_y_start_m
            st.cutter_y_m = float(ends[task.section])
            for t in self._tsrs[task.section]:
                self.exposure.open((task.cycle, int(t)), self.t)
            if task.section == pass_order(lay.n_sections, direction)[-1]:
                st.first_cut_of_pass = True
                self._release_cycle()
        elif kind is TaskKind.FLIT:  # to the end where the next pass starts
            following = self.pass_directions[task.cycle + 1]
            st.cutter_y_m = 0.0 if following == RIGHTWARDS else self.layout.face_length_m
        elif kind is TaskKind.FILL:
            self.subsystems.on_fill_end()
        elif kind is TaskKind.PUSH:
            if outcome.stalled:
                self._log_refusal(task, "push_stalled")
        elif kind is TaskKind.ADVANCE:
            tsr = int(self._tsrs[task.section][task.tsr])
            st.support_x_m[tsr][task.support - 1] += self._web
            st.setting_pressure_pa[tsr][task.support - 1] = self.stable_by_section[task.section]
            if task.support == 1:
                self.exposure.close((task.cycle, tsr), self.t)
            else:
                self.subsystems.on_support_2(st.support_x_m[tsr][1])
            if outcome.slipped:
                self.events.append(
                    Event(
                        self.t, "error", task.robots[0], f"stationary part slipped during {task.id}"
                    )
                )
        if outcome.force_peak_n > outcome.force_limit_n:
            self.events.append(
                Event(
                    self.t,
                    "error",
                    task.robots[0],
                    f"{task.id} needed {outcome.force_peak_n:.0f} N, "
                    f"limit {outcome.force_limit_n:.0f} N",
                )
            )

    def _log_refusal(self, task: Task, reason: str) -> None:
        self.refusals[reason] += 1
        self.events.append(
            Event(self.t, "warning", task.robots[0], f"gate refused {task.id}: {reason}")
        )

    def next_event_s(self) -> float:
        """When the next pending event (a task end, a fault, a repair, a shift change) is
        due, in s; inf when none is left."""
        while self._heap and self._is_stale(self._heap[0]):
            heapq.heappop(self._heap)
        return self._heap[0][0] if self._heap else math.inf

    def advance(self, until_s: float) -> bool:
        """Jump the clock to the next event (a task completion, a fault, a repair), at most
        ``until_s``, and handle every event then. Returns False when none is left."""
        while self._heap and self._is_stale(self._heap[0]):
            heapq.heappop(self._heap)
        if not self._heap or self._heap[0][0] > until_s:
            self.usage.on_interval(self.t, until_s, self)
            self.t = until_s
            return False
        end = self._heap[0][0]
        self.usage.on_interval(self.t, end, self)
        self.t = end
        self.faults.apply_leaks()
        while self._heap and self._heap[0][0] <= end + 1e-9:
            entry = heapq.heappop(self._heap)
            if self._is_stale(entry):
                continue
            item = entry[2]
            if isinstance(item, Task):
                self._finish(item)
            else:
                item()
        self._dispatch_scheduled()
        if self.debug:
            check_invariants(self)
        return True

    def _is_stale(self, entry: tuple[float, int, Task | Callable[[], None]]) -> bool:
        """A task entry superseded by a later end (its robot was held)."""
        item = entry[2]
        return isinstance(item, Task) and self._task_end.get(item) != entry[0]

    def _finish(self, task: Task) -> None:
        ready, start, outcome, fault_s = self.running.pop(task)
        del self._task_end[task]
        for robot in task.robots:
            self._free_since[robot] = self.t
            own_busy = f"busy:{robot}"
            for other in [tk for tk, why in self.blocked.items() if why == own_busy]:
                del self.blocked[other]  # it waited on its robot's work, which is over
        record = TaskRecord(
            task,
            self._robots_of.pop(task),
            ready,
            start,
            self.t,
            self._waited.pop(task, ""),
            outcome,
            fault_s,
        )
        self.records.append(record)
        self.totals.add(record)
        self._warn_on_limits(task, outcome)
        windows = self.delay_windows.pop(task, [])
        self.usage.on_record(record, windows)
        if self.keep_history:
            self.delay_history.extend((task, *window) for window in windows)
        self.chain.finish(record)
        if task.kind in (TaskKind.ADVANCE, TaskKind.PUSH, TaskKind.PULL):
            predicted = None
            if task.kind is TaskKind.ADVANCE:
                setpoint = self._setpoint_of.pop(task)
                self._add_drive_margin(task, setpoint, outcome)
                predicted = self.predictor.advance_at(
                    task.support,
                    setpoint,
                    self.stable_by_section[task.section],
                    self.believed_friction[task.section],
                )
            if self.faults.on_outcome(task, outcome, predicted):
                if task.kind is TaskKind.ADVANCE:  # the move stopped: reset its pressure
                    tsr = int(self._tsrs[task.section][task.tsr])
                    self.state.setting_pressure_pa[tsr][task.support - 1] = self.stable_by_section[
                        task.section
                    ]
                return
        if task.kind is TaskKind.PUSH and not self._pass_pushed(task, outcome):
            self.retry(task)  # a half push: the rest of the pass is pushed later
            return
        self.done.add(task)
        self._on_end(task, outcome)
        if task.kind not in SCHEDULED_KINDS:
            self._count_done(task)
        for succ in list(self.graph.successors[task]):
            self._maybe_ready(succ)

    def _pass_pushed(self, task: Task, outcome: Outcome) -> bool:
        """Move a section's conveyor line by a finished push; True when its pass is whole."""
        s = task.section
        self.state.conveyor_offset_m[s] += outcome.stroke_m
        self.pass_pushed_m[s] += outcome.stroke_m
        if self.push_rest_m(s) > 1e-9:
            return False
        self.pass_pushed_m[s] = 0.0
        return True

    def _add_drive_margin(self, task: Task, setpoint_pa: float, outcome: Outcome) -> None:
        """Fold a finished drive's safety margin (``model.drive_margin``) into the totals."""
        margin = _drive_margin(
            self.predictor,
            task.support,
            setpoint_pa,
            outcome.force_peak_n,
            outcome.force_limit_n,
            outcome.friction_margin,
        )
        self.totals.drive_margin_sum += margin
        self.totals.drives += 1

    def _count_done(self, task: Task) -> None:
        """One task fewer left in its cycle; the cycle is done when none is left."""
        self._remaining[task.cycle] -= 1
        if self._remaining[task.cycle] == 0:
            self.cycle_end_s.append(self.t)
            self.events.append(Event(self.t, "info", "face", f"cycle {task.cycle} done"))
            self._prune(task.cycle)

    def _warn_on_limits(self, task: Task, outcome: Outcome) -> None:
        """A move that met its cylinder relief, or whose stationary part kept less friction
        margin than the gate asks, is a warning that names the task (Rerun's event log)."""
        if outcome.force_peak_n >= RELIEF_FRACTION * outcome.force_limit_n:
            self.log(
                "warning",
                task.robots[0],
                f"{task.id} reached its cylinder relief: {outcome.force_peak_n / 1e3:.1f} kN "
                f"of {outcome.force_limit_n / 1e3:.1f} kN",
            )
        if outcome.friction_margin < MIN_FRICTION_MARGIN:
            self.log(
                "warning",
                task.robots[0],
                f"{task.id}: stationary friction margin {outcome.friction_margin:+.1%}, "
                f"below the gate's {MIN_FRICTION_MARGIN:+.0%}",
            )

    def _prune(self, cycle: int) -> None:
        """Forget the graph of cycles that are fully done, keeping memory flat. Without
        ``keep_history``, also forget the records, events and exposure steps from before
        the last finished cycle (the KPIs read running totals and that cycle's records)."""
        old = [tk for tk in self.graph.rank if tk.cycle < cycle and tk in self.done]
        self.graph.remove(old)
        self.done.difference_update(old)
        if not self.keep_history:
            self.records = [r for r in self.records if r.task.cycle >= cycle]
            since = self.cycle_end_s[-2] if len(self.cycle_end_s) > 1 else 0.0
            self.events = [e for e in self.events if e.t_s >= since]
            self.exposure.series = [p for p in self.exposure.series if p[0] >= since]

    def waited_on(self, task: Task) -> str:
        """What held a running task's start after it was ready ("" if nothing)."""
        return self._waited.get(task, "")

    def note_blocked(self, task: Task, reason: str) -> None:
        """Record that ``task`` was ready but held by ``reason`` (counted once per reason)."""
        if self.blocked.get(task) == reason or reason.startswith("roster:"):
            return  # the calendar holds every task alike; the time usage shows it
        self.blocked[task] = reason
        if not reason.startswith("busy:"):
            self._log_refusal(task, reason)


# The gates' pressure windows, cached per predictor (one per scenario, shared by the
# episodes of an env): the gates ask for the same few pressures at every event.
@functools.lru_cache(maxsize=1024)
def setpoint_in_window(
    predictor: FastExecutor,
    moving: int,
    stationary_pa: float,
    setpoint_pa: float,
    p_max_pa: float,
) -> bool:
    """A moving part's setpoint lies in its window, given the stationary pressure."""
    tsr = predictor.tsr
    window = pressure_window(
        tsr.model, moving, stationary_pa, predictor.p_min_pa, p_max_pa, tsr.drive.a_max
    )
    return bool(window.contains(setpoint_pa))


@functools.lru_cache(maxsize=1024)
def drive_window_pa(
    predictor: FastExecutor,
    moving: int,
    stationary_pa: float,
    p_max_pa: float,
    friction_factor: float,
) -> tuple[float, float]:
    """The feasible setting-pressure window (low, upper) in Pa of moving part ``moving``
    (see Simulation.drive_window_pa)."""
    tsr = predictor.tsr
    window = pressure_window(
        tsr.model, moving, stationary_pa, predictor.p_min_pa, p_max_pa, tsr.drive.a_max
    )
    low, upper = float(window.low), float(window.upper)
    if not low < upper:
        return low, upper
    # The drive's peak force is affine in the moving pressure (Eq. 8-11): solve for
    # the pressure at which it reaches the least force the move may take.
    peak_low = predictor.advance_at(moving, low, stationary_pa, friction_factor)
    peak_up = predictor.advance_at(moving, upper, stationary_pa, friction_factor)
    if not peak_up.stalled and peak_up.friction_margin >= MIN_FRICTION_MARGIN:
        return low, upper
    force_low = drive_peak_n(predictor, moving, low, friction_factor)
    force_up = drive_peak_n(predictor, moving, upper, friction_factor)
    holding = (peak_low.friction_margin + 1.0) * force_low
    most = min(peak_low.force_limit_n, holding)
    return low, low + (most - force_low) * (upper - low) / (force_up - force_low)


@functools.lru_cache(maxsize=1024)
def _drive_margin(
    predictor: FastExecutor,
    moving: int,
    setpoint_pa: float,
    force_n: float,
    force_limit_n: float,
    friction_margin: float,
) -> float:
    """model.drive_margin with the scenario's TSR and p_min, cached per predictor: fast
    drives repeat the same few (pressure, force) cases."""
    return drive_margin(
        predictor.tsr.model,
        moving,
        setpoint_pa,
        predictor.p_min_pa,
        force_n,
        force_limit_n,
        friction_margin,
    )


#: The S-bend gate's lengths, shared by every run (the gate asks at every event).
_sbend_min_length_m = functools.lru_cache(maxsize=1024)(sbend_min_length_m)


def drive_peak_n(
    predictor: FastExecutor, moving: int, moving_pa: float, friction_factor: float
) -> float:
    """The breakaway cylinder force in N of driving part ``moving`` set at ``moving_pa``
    (uncapped by the cylinder's limit, unlike a stalled Outcome's)."""
    model = predictor.tsr.model
    if friction_factor != 1.0:
        model = replace(model, fs=model.fs * friction_factor, fd=model.fd * friction_factor)
    return float(drive_force(model, moving, moving_pa, 0.0, predictor.profile.accel))


Policy = Callable[[Simulation], None]


def scheduler_policy(sim: Simulation) -> None:
    """The built-in scheduler: start every ready task whose gates are met, in order."""
    for task in sim.ready_tasks():
        reason = sim.gate(task)
        if reason is None:
            sim.start(task)
        else:
            sim.note_blocked(task, reason)


def run_simulation(
    sim: Simulation,
    hours: float,
    policy: Policy = scheduler_policy,
    progress: Callable[[float], None] | None = None,
) -> Simulation:
    """Run ``policy`` on ``sim`` for ``hours`` of simulated time."""
    horizon = hours * 3600.0
    while sim.t < horizon:
        policy(sim)
        if not sim.advance(horizon):
            break
        if progress is not None:
            progress(sim.t)
    sim.t = horizon if sim.t < horizon else sim.t
    sim.exposure.finish(sim.t)
    return sim


def face_advance_m(sim: Simulation) -> float:
    """Face advance in m: the mean advance of the TSRs' support 2."""
    return float(np.mean([x[1] for x in sim.state.support_x_m]))

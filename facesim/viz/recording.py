"""Write a run's step records as a Rerun recording (.rrd) for reviewing a shift.

An observer: it reads the RunResult's records, events, exposure series and KPIs and never
touches the simulation. Long series go through ``send_columns``; the plan view is sampled
at task boundaries plus every ``sample_s`` of simulated time.

Plan view coordinates: the view's horizontal axis is the face (layout y, left roadway at
0) and its vertical axis points against the advance (view v = −layout x), so the coal
wall is at the top and the face advances upward.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import rerun as rr

from facesim.errors import UserInputError
from facesim.io import atomic_target
from facesim.layout import FaceLayout
from facesim.plan.tasks import Task, TaskKind, cycle_graph
from facesim.viz.blueprint import default_blueprint, kpi_markdown
from facesim.viz.forces import Series, measured_forces, tsr_series
from facesim.viz.poses import FacePoses, State, cycle_at, face_poses, robot_states, sample_times

if TYPE_CHECKING:
    from facesim.api import RunResult

APPLICATION_ID = "facesim"
ROADWAY_WIDTH_M = 4.0  # drawn width of each roadway (display only; not a scenario value)
CUTTER_LENGTH_M = 2.0  # drawn length of the cutter along the face (display only)

STATE_COLOURS = {
    State.SET: (120, 170, 120, 255),
    State.WAITING: (235, 170, 40, 255),
    State.WORKING: (60, 130, 235, 255),
    State.FAULT: (220, 40, 40, 255),
}
STATE_NAMES = {State.SET: "set", State.WAITING: "waiting", State.WORKING: "driving"}
STATE_NAMES[State.FAULT] = "fault"
TASK_COLOURS = {
    "pending": (150, 150, 150, 255),
    "waiting": STATE_COLOURS[State.WAITING],
    "running": STATE_COLOURS[State.WORKING],
    "fault": STATE_COLOURS[State.FAULT],
    "done": STATE_COLOURS[State.SET],
}

ABOUT = """# facesim recording: what is measured and what is drawn

- **Plan view** (`face/`): poses rebuilt from the step records, exact at task boundaries
  and interpolated linearly over each move, sampled every {sample_s:g} s of sim time.
  The conveyor's S-bend is drawn from the sections' pushed offsets with the
  articulation-limited bend length; it is not a measured pan chain.
  Colours: green set, amber waiting, blue driving, red fault.
- **Cylinder force** (`tsr/*/force_kn`): `record_peak` and `limit` are the step records'
  values (the {fidelity} executor: {peak_source}). `drive_profile` is a **closed-form**
  sample of the §4.4 drive (drive_force at the profile's speed and acceleration, every
  {force_sample_s:g} s), not a measurement. In `physics` fidelity, `measured` is pymunk's
  cylinder force along each drive, one row per second of simulated time.
- **Friction margin** (`tsr/*/friction_margin`): closed form along each drive, the
  stationary part's breakaway over the drive force, minus one.
- **Setting pressures** (`tsr/*/pressure_mpa`): the setpoints the simulation applies,
  with the scenario's p_min (roof) and p_max (floor).
- **Task graph** (`tasks/c*`): each cycle's tasks coloured pending, waiting, running,
  fault or done; tasks still open at the end of the run are not in the records.
"""


@dataclass(frozen=True)
class RecordingOptions:
    """How densely to log: plan-view samples and drive-force samples, in s of sim time."""

    sample_s: float = 10.0
    force_sample_s: float = 1.0

    def __post_init__(self) -> None:
        for name in ("sample_s", "force_sample_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise UserInputError(name, f"a number of seconds > 0, got {value!r}")


def _uv(x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Plan (x, y) to view coordinates (y, −x)."""
    return np.stack([np.asarray(y_m, dtype=float), -np.asarray(x_m, dtype=float)], axis=-1)


def _box_columns(
    x_lo: np.ndarray, x_hi: np.ndarray, y_lo: np.ndarray, y_hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half sizes in view coordinates of plan boxes."""
    centres = _uv((x_lo + x_hi) / 2, (y_lo + y_hi) / 2)
    half = np.stack([np.abs(y_hi - y_lo) / 2, np.abs(x_hi - x_lo) / 2], axis=-1)
    return centres, half


class _Writer:
    """Logs one RunResult into one RecordingStream."""

    def __init__(self, result: RunResult, rec: rr.RecordingStream, options: RecordingOptions):
        self.result = result
        self.rec = rec
        self.options = options
        self.sim = result.simulation
        self.layout: FaceLayout = self.sim.layout
        self.scenario = result.scenario
        self.horizon_s = float(result.kpis.get("sim_time_s", self.sim.t))
        self.records = sorted(result.records, key=lambda r: (r.start_s, r.end_s))

    def _index(self, t_s: np.ndarray) -> list[rr.TimeColumn]:
        t_s = np.asarray(t_s, dtype=float)
        return [
            rr.TimeColumn("sim_time", duration=t_s),
            rr.TimeColumn("cycle", sequence=cycle_at(self.records, t_s)),
        ]

    def _scalars(self, path: str, series: Series, scale: float = 1.0) -> None:
        if series.t_s.size:
            self.rec.send_columns(
                path,
                indexes=self._index(series.t_s),
                columns=rr.Scalars.columns(scalars=series.value * scale),
            )

    def write(self) -> None:
        """Log everything: static geometry, plan view, series, graph, events, KPIs."""
        t_s = sample_times(self.records, self.horizon_s, self.options.sample_s)
        poses = face_poses(self.records, self.layout, self.scenario, t_s)
        self.static_geometry(poses)
        self.plan_view(poses)
        self.tsr_series()
        self.robot_timelines()
        self.task_graph()
        self.events()
        self.kpis()

    # -- plan view ----------------------------------------------------------------
    def static_geometry(self, poses: FacePoses) -> None:
        """Roadways, section boundaries and the starting coal wall, logged once."""
        lay = self.layout
        x_back = lay.platform_x_m - lay.platform_length_m / 2 - 1.0
        x_front = float(poses.cut_depth_m.max(initial=0.0)) + 1.0
        ys = np.array([[-ROADWAY_WIDTH_M, 0.0], [lay.face_length_m, lay.face_length_m + 4.0]])
        centres, half = _box_columns(np.full(2, x_back), np.full(2, x_front), ys[:, 0], ys[:, 1])
        self.rec.log(
            "face/roadways",
            rr.Boxes2D(
                centers=centres,
                half_sizes=half,
                colors=(90, 90, 90, 255),
                labels=["left roadway", "right roadway"],
            ),
            static=True,
        )
        bounds = np.unique(np.concatenate([lay.section_y_start_m, lay.section_y_end_m]))
        self.rec.log(
            "face/sections",
            rr.LineStrips2D(
                [_uv(np.array([x_back, x_front]), np.full(2, y)) for y in bounds],
                colors=(70, 70, 70, 255),
                radii=0.02,
            ),
            static=True,
        )
        self.rec.log(
            "face/wall_start",
            rr.LineStrips2D(
                [_uv(np.zeros(2), np.array([0.0, lay.face_length_m]))],
                colors=(110, 110, 110, 255),
                radii=0.03,
            ),
            static=True,
        )
        self.rec.log(
            "face/sections/labels",
            rr.Points2D(
                _uv(np.full(lay.n_sections, x_front), lay.section_y_centre_m),
                labels=[f"section {s}" for s in range(lay.n_sections)],
                radii=0.01,
            ),
            static=True,
        )

    def plan_view(self, poses: FacePoses) -> None:
        """Cutter, wall, conveyor S-bend, TSR parts, platforms and unsupported roof per sample."""
        lay, rec = self.layout, self.rec
        index = self._index(poses.t_s)
        n = poses.t_s.size
        # The coal wall: a staircase over the sections, end zones following their neighbour.
        edges = np.concatenate([[0.0], lay.section_y_end_m[:-1], [lay.face_length_m]])
        wall_y = np.repeat(edges, 2)[1:-1]
        wall_x = np.repeat(poses.cut_depth_m, 2, axis=1)
        rec.send_columns(
            "face/wall",
            indexes=index,
            columns=rr.LineStrips2D.columns(strips=list(_uv(wall_x, np.tile(wall_y, (n, 1))))),
        )
        rec.log("face/wall", rr.LineStrips2D.from_fields(colors=(30, 30, 30, 255)), static=True)

        cutter_x, cutter_y = poses.cutter_xy_m[:, 0], poses.cutter_xy_m[:, 1]
        centres, half = _box_columns(
            cutter_x - lay.web_depth_m / 2,
            cutter_x + lay.web_depth_m / 2,
            cutter_y - CUTTER_LENGTH_M / 2,
            cutter_y + CUTTER_LENGTH_M / 2,
        )
        rec.send_columns(
            "face/cutter",
            indexes=index,
            columns=rr.Boxes2D.columns(centers=centres, half_sizes=half),
        )
        rec.log(
            "face/cutter",
            rr.Boxes2D.from_fields(colors=(200, 60, 200, 255), labels="cutter"),
            static=True,
        )

        rec.send_columns(
            "face/conveyor",
            indexes=index,
            columns=rr.LineStrips2D.columns(strips=list(self._conveyor_strips(poses))),
        )
        rec.log(
            "face/conveyor",
            rr.LineStrips2D.from_fields(colors=(230, 200, 60, 255), radii=lay.pan_width_m / 2),
            static=True,
        )

        tw = lay.tsr_width_m
        parts = (
            (lay.support_1_x_m, lay.support_1_base_length_m),
            (lay.support_2_x_m, lay.support_2_base_length_m),
        )
        for j in range(lay.n_tsrs):
            y = float(lay.tsr_y_m[j])
            for p, (x0, length) in enumerate(parts, start=1):
                x = x0 + poses.support_x_m[:, j, p - 1]
                centres, half = _box_columns(
                    x - length / 2, x + length / 2, np.full(n, y - tw / 2), np.full(n, y + tw / 2)
                )
                self._state_boxes(
                    f"face/tsr/{j}/support_{p}",
                    index,
                    centres,
                    half,
                    poses.support_state[:, j, p - 1],
                )
        for s in range(lay.n_sections):
            x = lay.platform_x_m + poses.platform_x_m[:, s]
            half_len = lay.platform_length_m / 2
            centres, half = _box_columns(
                x - half_len,
                x + half_len,
                np.full(n, lay.section_y_start_m[s] + 0.1),
                np.full(n, lay.section_y_end_m[s] - 0.1),
            )
            self._state_boxes(
                f"face/platform/{s}", index, centres, half, poses.platform_state[:, s]
            )
        self._unsupported_roof(poses, index)

    def _state_boxes(
        self,
        path: str,
        index: list[rr.TimeColumn],
        centres: np.ndarray,
        half: np.ndarray,
        state: np.ndarray,
    ) -> None:
        palette = np.array([STATE_COLOURS[State(k)] for k in range(len(State))], dtype=np.uint8)
        self.rec.send_columns(
            path,
            indexes=index,
            columns=rr.Boxes2D.columns(centers=centres, half_sizes=half, colors=palette[state]),
        )

    def _conveyor_strips(self, poses: FacePoses) -> np.ndarray:
        """The pan chain's joints per sample in view coordinates.

        A pan lies at least as far forward as any section's offset less the web per
        S-bend length times its distance from that section (the articulation limit).
        """
        lay = self.layout
        joints_y = np.append(lay.pan_y_start_m, lay.pan_y_start_m[-1] + lay.pan_length_m)
        lo, hi = lay.section_y_start_m, lay.section_y_end_m
        lo = np.where(np.arange(lay.n_sections) == 0, 0.0, lo)
        hi = np.where(np.arange(lay.n_sections) == lay.n_sections - 1, joints_y[-1], hi)
        dist = np.maximum(0.0, np.maximum(lo[None, :] - joints_y[:, None], joints_y[:, None] - hi))
        slope = lay.web_depth_m / lay.sbend_min_length_m
        offset = np.max(poses.conveyor_offset_m[:, None, :] - slope * dist[None], axis=2)
        return _uv(lay.conveyor_x_m + offset, np.broadcast_to(joints_y, offset.shape))

    def _unsupported_roof(self, poses: FacePoses, index: list[rr.TimeColumn]) -> None:
        """Cut roof ahead of each support 1's top beam: one box per open strip."""
        lay = self.layout
        sec = lay.tsr_section
        wall = poses.cut_depth_m[:, sec]
        beam = poses.support_x_m[:, :, 0]
        open_ = wall - beam > 1e-6
        rows, tsrs = np.nonzero(open_)
        y = lay.tsr_y_m[tsrs]
        centres, half = _box_columns(
            beam[rows, tsrs], wall[rows, tsrs], y - lay.tsr_width_m / 2, y + lay.tsr_width_m / 2
        )
        self.rec.send_columns(
            "face/roof/unsupported",
            indexes=index,
            columns=rr.Boxes2D.columns(centers=centres, half_sizes=half).partition(
                open_.sum(axis=1)
            ),
        )
        self.rec.log(
            "face/roof/unsupported",
            rr.Boxes2D.from_fields(colors=(220, 40, 40, 110)),
            static=True,
        )

    # -- series -------------------------------------------------------------------
    def tsr_series(self) -> None:
        """Cylinder force and limit, setting pressures with p_min/p_max, friction margin."""
        rec, opts = self.rec, self.options
        ends = Series(np.array([0.0, self.horizon_s]), np.ones(2))
        peak_source = (
            "measured by pymunk" if self.scenario.run.fidelity == "physics" else ("closed form")
        )
        traces = getattr(self.sim.executor, "series", [])
        for j in range(self.layout.n_tsrs):
            base = f"tsr/{j}"
            ts = tsr_series(
                self.records, self.scenario, divmod(j, 2), self.horizon_s, opts.force_sample_s
            )
            self._scalars(f"{base}/force_kn/drive_profile", ts.force_profile_n, 1e-3)
            if traces:
                measured = measured_forces(self.records, traces, divmod(j, 2))
                self._scalars(f"{base}/force_kn/measured", measured, 1e-3)
            self._scalars(f"{base}/force_kn/record_peak", ts.force_peak_n, 1e-3)
            self._scalars(f"{base}/force_kn/limit", ts.force_limit_n, 1e-3)
            self._scalars(f"{base}/friction_margin", ts.friction_margin)
            for p in (1, 2):
                self._scalars(f"{base}/pressure_mpa/support_{p}", ts.pressure_pa[p - 1], 1e-6)
            self._scalars(f"{base}/pressure_mpa/p_min", ends, self.sim.p_min_pa * 1e-6)
            self._scalars(f"{base}/pressure_mpa/p_max", ends, self.sim.p_max_pa * 1e-6)
            styles = {
                "force_kn/drive_profile": (
                    "cylinder force (closed-form drive profile)",
                    60,
                    130,
                    235,
                ),
                "force_kn/limit": ("cylinder limit (record)", 220, 40, 40),
                "force_kn/measured": ("cylinder force (pymunk, measured)", 30, 30, 30),
                "pressure_mpa/support_1": ("support 1 base pressure", 60, 130, 235),
                "pressure_mpa/support_2": ("support 2 base pressure", 120, 170, 120),
                "pressure_mpa/p_min": ("p_min (roof)", 235, 170, 40),
                "pressure_mpa/p_max": ("p_max (floor)", 220, 40, 40),
                "friction_margin": ("stationary friction margin (closed form)", 120, 170, 120),
            }
            if not traces:
                del styles["force_kn/measured"]
            for leaf, (name, *rgb) in styles.items():
                rec.log(f"{base}/{leaf}", rr.SeriesLines(names=name, colors=rgb), static=True)
            rec.log(
                f"{base}/force_kn/record_peak",
                rr.SeriesPoints(names=f"peak per move ({peak_source})", colors=(30, 30, 30)),
                static=True,
            )
        exposure = self.result.exposure_series
        if exposure:
            area = np.array(exposure, dtype=float)
            self._scalars("roof/unsupported_area_m2", Series(area[:, 0], area[:, 1]))
            rec.log(
                "roof/unsupported_area_m2",
                rr.SeriesLines(names="unsupported roof area (m²)", colors=(220, 40, 40)),
                static=True,
            )

    def robot_timelines(self) -> None:
        """One state lane per robot, logged only where its state changes."""
        t_s = sample_times(self.records, self.horizon_s, self.horizon_s)
        labels = [STATE_NAMES[State(k)] for k in range(len(State))]
        labels[State.SET] = "idle"
        labels[State.WORKING] = "working"
        for robot, state in robot_states(t_s, self.records, list(self.sim.robots)).items():
            change = np.flatnonzero(np.diff(state, prepend=-1) != 0)
            path = f"robots/{robot}"
            self.rec.send_columns(
                path,
                indexes=self._index(t_s[change]),
                columns=rr.StateChange.columns(state=[labels[k] for k in state[change]]),
            )
            self.rec.log(
                path,
                rr.StateConfiguration(
                    values=labels, colors=[STATE_COLOURS[State(k)] for k in range(len(State))]
                ),
                static=True,
            )

    # -- task graph ---------------------------------------------------------------
    def task_graph(self) -> None:
        """Each recorded cycle's task graph, its node colours changing with task states."""
        by_cycle: dict[int, dict[Task, Any]] = {}
        for r in self.records:
            by_cycle.setdefault(r.task.cycle, {})[r.task] = r
        for k, done in sorted(by_cycle.items()):
            g = cycle_graph(self.layout, self.scenario, k)
            tasks = sorted(g.nodes)
            ids = [tk.id for tk in tasks]
            path = f"tasks/c{k}"
            first = min(r.ready_s for r in done.values())
            self.rec.set_time("sim_time", duration=first)
            self.rec.set_time("cycle", sequence=k)
            self.rec.log(
                path,
                rr.GraphNodes(
                    node_ids=ids,
                    labels=[i.split("/", 1)[1] for i in ids],
                    positions=[_graph_position(tk, g.nodes[tk]["rank"], k) for tk in tasks],
                    colors=[TASK_COLOURS["pending"]] * len(ids),
                ),
                rr.GraphEdges(edges=[(a.id, b.id) for a, b in g.edges], graph_type="directed"),
            )
            changes = sorted(
                {t for r in done.values() for t in (r.ready_s, r.start_s, r.end_s - r.fault_s)}
                | {r.end_s for r in done.values()}
            )
            times = np.array(changes)
            colours = _task_colours(tasks, done, times)
            self.rec.send_columns(
                path,
                indexes=self._index(times),
                columns=rr.GraphNodes.columns(colors=colours.reshape(-1, 4)).partition(
                    [len(tasks)] * len(changes)
                ),
            )
            if len(done) == len(tasks):
                last = max(r.end_s for r in done.values())
                self.rec.set_time("sim_time", duration=last)
                self.rec.log(path, rr.Clear(recursive=False))

    # -- text -----------------------------------------------------------------------
    def events(self) -> None:
        """Events, gate refusals and why each waiting task waited, as one levelled log."""
        level = {"info": "INFO", "warning": "WARN", "error": "ERROR"}
        lines = [
            (e.t_s, level.get(e.level, "INFO"), f"{e.robot}: {e.text}") for e in self.result.events
        ]
        lines += [
            (
                r.start_s,
                "DEBUG",
                f"{r.robots[0]}: {r.task.id} started after waiting "
                f"{r.start_s - r.ready_s:.0f} s on {r.waited_on}",
            )
            for r in self.records
            if r.waited_on and r.start_s > r.ready_s
        ]
        if not lines:
            return
        lines.sort(key=lambda line: line[0])
        self.rec.send_columns(
            "events",
            indexes=self._index(np.array([line[0] for line in lines])),
            columns=rr.TextLog.columns(
                text=[line[2] for line in lines], level=[line[1] for line in lines]
            ),
        )

    def kpis(self) -> None:
        """The KPIs as a markdown document at the end of the run, and the notes, static."""
        opts = self.options
        fidelity = self.scenario.run.fidelity
        self.rec.log(
            "about",
            rr.TextDocument(
                ABOUT.format(
                    sample_s=opts.sample_s,
                    force_sample_s=opts.force_sample_s,
                    fidelity=fidelity,
                    peak_source="pymunk, measured"
                    if fidelity == "physics"
                    else "the model in closed form",
                ),
                media_type="text/markdown",
            ),
            static=True,
        )
        self.rec.set_time("sim_time", duration=self.horizon_s)
        self.rec.set_time(
            "cycle", sequence=int(cycle_at(self.records, np.array([self.horizon_s]))[0])
        )
        self.rec.log(
            "kpis", rr.TextDocument(kpi_markdown(self.result.kpis), media_type="text/markdown")
        )


def _graph_position(task: Task, rank: int, cycle: int) -> tuple[float, float]:
    """A fixed layout: sections left to right, each section's chain downward, cycles stacked."""
    chain = {
        TaskKind.CUT: 0,
        TaskKind.PUSH: 1 + task.passno,
        TaskKind.ADVANCE: 20 + 2 * task.tsr + task.support,
        TaskKind.PULL: 30,
        TaskKind.BOLT: 31,
        TaskKind.END_SUPPORT: -2,
        TaskKind.FLIT: -2,
    }[task.kind]
    return 120.0 * rank, 60.0 * chain + 2400.0 * cycle


def _task_colours(tasks: list[Task], done: dict[Task, Any], t_s: np.ndarray) -> np.ndarray:
    """RGBA [time, task] of each task's state at ``t_s``: pending until ready (and for tasks
    without a record), then waiting, running, fault (the repair) and done."""
    never = np.inf
    bounds = np.array(
        [
            (r.ready_s, r.start_s, r.end_s - r.fault_s, r.end_s)
            if (r := done.get(tk)) is not None
            else (never,) * 4
            for tk in tasks
        ]
    )
    stage = (t_s[:, None, None] >= bounds[None, :, :]).sum(axis=2)
    palette = np.array(
        [TASK_COLOURS[k] for k in ("pending", "waiting", "running", "fault", "done")],
        dtype=np.uint8,
    )
    return palette[stage]


def write_recording(
    result: RunResult,
    path: str | os.PathLike[str],
    spawn: bool = False,
    options: RecordingOptions | None = None,
) -> Path:
    """Write ``result`` as a .rrd at ``path`` atomically; with ``spawn``, open it in a viewer.

    Returns the path written.
    """
    target = Path(path)
    sc = result.scenario
    rec = rr.RecordingStream(
        APPLICATION_ID,
        recording_id=f"{sc.name}-{sc.strategy.name}-{sc.run.fidelity}-seed{sc.run.seed}",
        send_properties=False,
    )
    with atomic_target(target, suffix=".rrd") as tmp:
        rec.save(tmp, default_blueprint=default_blueprint(result.simulation.layout.n_tsrs))
        _Writer(result, rec, options or RecordingOptions()).write()
        rec.flush()
        rec.disconnect()
    if spawn:
        subprocess.Popen([sys.executable, "-m", "rerun", str(target)])  # noqa: S603
    return target


def view_recording(path: str | os.PathLike[str]) -> int:
    """Open the recording at ``path`` in the Rerun viewer; return the viewer's exit code."""
    return subprocess.call([sys.executable, "-m", "rerun", str(path)])  # noqa: S603

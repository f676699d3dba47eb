"""The face world in plan view: every TSR, the conveyor, the cutter, platforms, end supports.

Only the bodies a command moves, and the parts that react to it, are put into the
pymunk space for that command; everything else is set and out of the space, so an
idle face costs nothing and a step costs the same on a 15 m and a 200 m face.

- TSRs are :class:`TsrRig` s (two friction parts and their moving cylinders).
- Pans are dynamic bodies joined by PivotJoints with a RotaryLimitJoint (the
  articulation limit), each with floor friction by the pivot idiom. A push brings in
  the pans within one S-bend length plus two of the pushed pans (or up to a locked
  TSR's pan, which holds); the chain beyond them is held where it lies across the
  face (x) but free to be drawn along it (y), with the articulation limit against the
  first pan outside.
- A push cylinder joins each TSR's support 1 to its pan, and the end-zone pans have
  one each on their end support. A push brings the pushed pans to an absolute
  conveyor line (their offset from the initial line), and *lays the S-bend with the
  other cylinders in the window*: on each side the bend is planned as a tent of equal
  joint angles (``_BEND_ARTICULATION`` of the limit) from the new line down to where
  the chain leaves the window, and every cylinder whose pan lies behind the plan
  extends to it, in step with the pushed ones. So each pan slides against its own
  friction (``derived.conveyor_push_n``). Dragged by the pushed pans alone, a chain
  with friction bends to its limit at the joints next to them and the rest turns as
  one lever: that gave 200 kN pushes against 40 kN of friction. The end zones go with
  the face-end TSRs. The pushed TSRs' relay bars run in a guide along x on support 1,
  so the pushed pans keep their place along the face; without it the chain crept
  1.4 m along the face in an 8 h shift. A guide holds its pan along the face with at
  most the pans' friction (``derived.conveyor_push_n``), as a guide's clearance would:
  rigid guides on two TSRs fix two points of the pans 2 m apart along the face, which
  pans that a neighbour's bend has turned cannot span, so they pulled both supports
  aside until they slipped (78 kN pushes, 8.8x the closed form, in 3 of 36 shifts).
- pymunk's RotaryLimitJoint acts only once a joint is past its limit, and an
  iterative solver lets it yield under load, so the solver limit sits at
  ``_LIMIT_INSET`` of the articulation limit, and once a push cylinder carries more
  than ``_ACCURATE_LOAD`` times its pans' friction (it is pushing the chain against
  its limits, towards a stall) the rest of that push is solved in
  ``_ACCURATE_SUBSTEPS`` sub-steps of ``_ACCURATE_ITERATIONS``. Measured over 504
  pushes against neighbours locked 1–8 TSRs away (or none) on 15–200 m faces, every
  stall came at the cylinder limit and no joint passed 0.971 of the articulation
  limit; in 8 h shifts (every strategy) the joints stay within 0.88 of it. Pans keep
  their real yaw inertia: scaled up, the bend's cylinders fight each other through the
  stiffened pans. The constraints are added from the pushed pans outwards, so one
  Gauss-Seidel sweep carries the push along the chain.
- Pulling cylinders join each TSR's support 2 to its section's platform, a friction
  part on the floor that may yaw, so the two parallel cylinders share its pull equally
  (with the yaw locked the split is statically indeterminate and pymunk loads one
  cylinder more than the other).
- A set part has slipped when its friction saturated and it slid more than
  ``_SLIP_DISTANCE_M`` during a command: the iterative solver lets a part that holds
  well within its friction creep by solver residuals, which is not a slip.
- The cutter and the end supports are kinematic: they move by whole moves of known
  duration (a traverse at cutting or flitting speed, an end-support move) with no
  small steps.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from facesim.errors import UserInputError
from facesim.model import drive_profile, floor_max_pressure
from facesim.physics import chipmunk as cp
from facesim.physics.commands import (
    AdvanceEndSupport,
    AdvanceSupport,
    Command,
    Hold,
    MoveCutter,
    MoveResult,
    PullPlatform,
    PushConveyor,
    still_result,
)
from facesim.physics.parts import FrictionPart, cold, make_cylinder
from facesim.physics.trace import FaceRecorder, FaceTrace
from facesim.physics.tsr import SOLVER_ITERATIONS, TsrRig
from facesim.scenario import derived
from facesim.scenario.layout import FaceLayout, sbend_joint_drops_m
from facesim.scenario.schema import Scenario

__all__ = [
    "AdvanceEndSupport",
    "AdvanceSupport",
    "Command",
    "FaceTrace",
    "FaceWorld",
    "Hold",
    "MoveCutter",
    "MoveResult",
    "PullPlatform",
    "PushConveyor",
]

_STALL_FORCE_FRACTION = 0.999
# A set part loaded to this share of its friction may start to slide: its friction
# limit follows its speed from the next step; below it, it sticks at static friction.
_NEAR_SLIP_FRACTION = 0.9
_STALL_LAG_M = 1e-3  # a cylinder at its limit force this far behind its stroke has stalled
_SLIP_DISTANCE_M = 1e-3  # a set part that slides more than 1 mm has slipped
_PUSH_RAMP_S = 1.0  # assumed: push cylinders reach their speed in 1 s
_LIMIT_INSET = 0.85  # solver limit / articulation limit; see module doc
_PUSH_SUBSTEPS = 2
_LIMIT_MAX_BIAS_RAD_S = 1e-3  # undo an overshoot gently, not by a force spike at the next push
_PUSH_ITERATIONS = 20
# A push cylinder loaded past 3x its pans' friction (derived.conveyor_push_n) drives
# the chain against its articulation limits; the rest of that push is solved this finely.
_ACCURATE_LOAD = 3.0
_ACCURATE_ITERATIONS = 200
_ACCURATE_SUBSTEPS = 8
_BEND_ARTICULATION = 0.8  # assumed: a planned S-bend keeps 20 % of each joint's articulation
_BEND_MIN_PUSH_M = 1e-3  # a bend cylinder whose pan is this close to its plan floats


class FaceWorld:
    """The whole face in one pymunk space, stepped only for the bodies a command moves.

    Args:
        layout: the face layout.
        scenario: the scenario it was built from.
        dt_s: physics step in s.
    """

    def __init__(self, layout: FaceLayout, scenario: Scenario, dt_s: float = 0.05) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise UserInputError("run.dt_s", f"a step > 0 s, got {dt_s!r}")
        self.layout, self.scenario, self.dt_s = layout, scenario, dt_s
        robots = scenario.robots
        floor = scenario.face.floor
        self.p_max_pa = float(floor_max_pressure(floor.ucs_pa, floor.c))
        self.space = pymunk.Space()
        self.space.iterations = SOLVER_ITERATIONS
        self.rigs = [
            TsrRig(
                robots.tsr, f"tsr{j}", y, layout.support_1_x_m, layout.support_2_x_m, self.p_max_pa
            )
            for j, y in enumerate(layout.tsr_y_m.tolist())
        ]
        conv = robots.conveyor
        half = layout.pan_length_m / 2
        self.alpha_rad = math.radians(conv.max_articulation_deg)
        solver_limit = _LIMIT_INSET * self.alpha_rad
        self.pans: list[pymunk.Body] = []
        self.pan_friction: list[tuple[pymunk.PivotJoint, pymunk.GearJoint]] = []
        g = robots.tsr.model.g
        slide = conv.floor_friction * conv.pan_mass_kg * g
        moment = conv.pan_mass_kg * (layout.pan_length_m**2 + layout.pan_width_m**2) / 12
        for y in layout.pan_y_centre_m.tolist():
            pan = pymunk.Body(conv.pan_mass_kg, moment)
            pan.position = (layout.conveyor_x_m, y)
            ground = pymunk.Body(body_type=pymunk.Body.STATIC)
            ground.position = pan.position
            pivot = pymunk.PivotJoint(ground, pan, (0, 0), (0, 0))
            gear = pymunk.GearJoint(ground, pan, 0.0, 1.0)
            pivot.max_bias = gear.max_bias = 0.0
            pivot.max_force = slide
            gear.max_force = slide * layout.pan_length_m / 4  # friction torque of a bar
            self.pans.append(pan)
            self.pan_friction.append((pivot, gear))
        self.pan_joints = []
        for a, b in zip(self.pans[:-1], self.pans[1:], strict=True):
            joint = pymunk.PivotJoint(a, b, (0, half), (0, -half))
            limit = pymunk.RotaryLimitJoint(a, b, -solver_limit, solver_limit)
            joint.collide_bodies = limit.collide_bodies = False
            limit.max_bias = _LIMIT_MAX_BIAS_RAD_S
            self.pan_joints.append((joint, limit))
        self.push_rams = []
        for j, rig in enumerate(self.rigs):
            pan = self.pans[int(layout.tsr_pan[j])]
            local_y = float(layout.tsr_y_m[j]) - pan.position.y
            self.push_rams.append(make_cylinder(rig.support_1.body, pan, (0, 0), (0, local_y)))
        self.push_closed_m = [_pin_length(ram) for ram in self.push_rams]
        # The relay bar runs in a guide on support 1: the pushed pans keep to their TSRs
        # along the face, so a bend's draw cannot make the chain creep along it.
        guide_m = 2 * (layout.conveyor_x_m - layout.support_1_x_m + conv.push_stroke_m)
        self.push_guides = [
            pymunk.GrooveJoint(ram.a, ram.b, (0, 0), (guide_m, 0), ram.anchor_b)
            for ram in self.push_rams
        ]
        for guide in self.push_guides:
            guide.max_force = derived.conveyor_push_n(scenario)
        self.end_bodies = []
        for y in layout.end_support_y_centre_m.tolist():
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            body.position = (layout.support_1_x_m, y)
            self.end_bodies.append(body)
        # The end-zone pans (outside the TSRs) are pushed by their end support, one
        # cylinder to each pan's centre; a pan dragged by the chain alone turns to its limit.
        self.end_rams: dict[pymunk.PinJoint, int] = {}
        rammed = layout.tsr_pan.min(), layout.tsr_pan.max()
        starts, ends = layout.end_support_y_start_m, layout.end_support_y_end_m
        for i, pan in enumerate(self.pans):
            if rammed[0] <= i <= rammed[1]:
                continue
            y = pan.position.y
            support = int(np.argmin(np.maximum(starts - y, y - ends)))  # covers, or nearest
            body = self.end_bodies[support]
            self.end_rams[make_cylinder(body, pan, (0, y - body.position.y), (0, 0))] = support
        self._index_push_cylinders()
        self.push_line_m = [0.0] * len(self.push_rams)  # conveyor line last pushed to, per TSR
        plat = robots.platform
        self.platforms = []
        for s, y in enumerate(layout.section_y_centre_m.tolist()):
            mu = plat.floor_friction
            part = FrictionPart(f"platform{s}", plat.mass_kg, layout.platform_x_m, y, mu, mu, 1.0)
            part.body.moment = (
                plat.mass_kg * (layout.platform_length_m**2 + layout.section_width_m**2) / 12
            )
            part.normal_n = plat.mass_kg * g
            self.platforms.append(part)
        self.pull_rams = []
        for j, rig in enumerate(self.rigs):
            platform = self.platforms[j // 2]
            local_y = float(layout.tsr_y_m[j]) - platform.body.position.y
            self.pull_rams.append(
                make_cylinder(rig.support_2.body, platform.body, (0, 0), (0, local_y))
            )
        self.cutter = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.cutter.position = (layout.conveyor_x_m, layout.cutter_y_m)
        self._window = layout.sbend_min_pans + 2
        self._accurate_push_n = _ACCURATE_LOAD * derived.conveyor_push_n(scenario)

    def _index_push_cylinders(self) -> None:
        """The pan each push cylinder pushes; the TSR of each TSR's cylinder."""
        self._ram_tsr = {ram: j for j, ram in enumerate(self.push_rams)}
        self._ram_pan = {ram: int(self.layout.tsr_pan[j]) for ram, j in self._ram_tsr.items()}
        self._ram_pan |= {ram: self.pans.index(ram.b) for ram in self.end_rams}

    def _cold_push(self, window: range) -> None:
        """Start a push's cylinders, guides and the window's pan constraints cold."""
        self.push_rams = [cold(ram) for ram in self.push_rams]
        self.push_guides = [cold(guide) for guide in self.push_guides]
        self.end_rams = {cold(ram): support for ram, support in self.end_rams.items()}
        self._index_push_cylinders()
        for i in window:
            pivot, gear = self.pan_friction[i]
            self.pan_friction[i] = (cold(pivot), cold(gear))
        for i in range(window.start, window.stop - 1):
            joint, limit = self.pan_joints[i]
            self.pan_joints[i] = (cold(joint), cold(limit))

    # -- state, read as arrays ----------------------------------------------------------

    def tsr_x_m(self) -> np.ndarray:
        """(n_tsrs, 2) x of support 1 and support 2 of every TSR."""
        return np.array(
            [(r.support_1.body.position.x, r.support_2.body.position.x) for r in self.rigs]
        )

    def pan_xy_m(self) -> np.ndarray:
        """(n_pans, 2) plan centres of the pans."""
        return np.array([tuple(p.position) for p in self.pans])

    def pan_angles_rad(self) -> np.ndarray:
        """Yaw of every pan in rad (0 along the face)."""
        return np.array([p.angle for p in self.pans])

    def joint_angles_rad(self) -> np.ndarray:
        """Articulation of every pan joint in rad (yaw of pan i+1 minus pan i)."""
        return np.diff(self.pan_angles_rad())

    def sbend_offset_m(self) -> np.ndarray:
        """Advance of every pan's centre from the initial conveyor line, in m."""
        return self.pan_xy_m()[:, 0] - self.layout.conveyor_x_m

    def push_pan_offsets_m(self) -> np.ndarray:
        """Per TSR, the advance in m of its push cylinder's anchor on its pan (the line
        a push brings it to) from the initial conveyor line."""
        x0 = self.layout.conveyor_x_m
        return np.array([ram.b.local_to_world(ram.anchor_b).x - x0 for ram in self.push_rams])

    @property
    def push_extension_m(self) -> list[float]:
        """Extension in m of every TSR's push cylinder (support 1 to its pan)."""
        return [
            _pin_length(ram) - closed
            for ram, closed in zip(self.push_rams, self.push_closed_m, strict=True)
        ]

    def set_tsr_x_m(self, advance_m: list[list[float]]) -> None:
        """Set every TSR's parts at rest at their advances ``[tsr][support - 1]`` in m
        (the face state's), on their lines along the face."""
        lay = self.layout
        x0 = (lay.support_1_x_m, lay.support_2_x_m)
        for rig, y, advances in zip(self.rigs, lay.tsr_y_m.tolist(), advance_m, strict=True):
            for part, x, advance in zip(rig.bodies, x0, advances, strict=True):
                part.position = (x + advance, y)
                part.velocity = (0.0, 0.0)

    def set_cylinder_factor(self, tsr: int, factor: float) -> None:
        """Leave ``factor`` of TSR ``tsr``'s moving-cylinder force (a stall fault)."""
        self._tsr(tsr).cylinder_factor = factor

    def set_friction_factor(self, section: int, factor: float) -> None:
        """Scale fs and fd of ``section``'s TSR parts and platform by ``factor`` (a wet floor)."""
        for j in self.layout.tsrs_of_section(section):
            self.rigs[j].support_1.scale_friction(factor)
            self.rigs[j].support_2.scale_friction(factor)
        self.platforms[section].scale_friction(factor)

    @property
    def end_support_x_m(self) -> np.ndarray:
        """x of every end support."""
        return np.array([body.position.x for body in self.end_bodies])

    def platform_x_m(self) -> np.ndarray:
        """x of every platform's centre."""
        return np.array([p.body.position.x for p in self.platforms])

    @property
    def cutter_y_m(self) -> float:
        """Cutter position along the face."""
        return float(self.cutter.position.y)

    # -- commands ---------------------------------------------------------------------------

    def run(self, command: Command, record: bool = False, record_every: int = 1) -> MoveResult:
        """Run ``command`` to completion, stepping only while something moves.

        With ``record``, the result's trace keeps every ``record_every``-th step.
        """
        if record_every < 1:
            raise UserInputError("record_every", f"a whole number >= 1, got {record_every!r}")
        if isinstance(command, PushConveyor):
            return self._push(command, record, record_every)
        if isinstance(command, AdvanceSupport):
            return self._advance(command, record, record_every)
        if isinstance(command, PullPlatform):
            return self._pull(command, record, record_every)
        if isinstance(command, MoveCutter):
            return self._move_cutter(command)
        if isinstance(command, AdvanceEndSupport):
            return self._end_support(command)
        if isinstance(command, Hold):
            if not (math.isfinite(command.duration_s) and command.duration_s >= 0):
                raise UserInputError("duration_s", f"a time >= 0 s, got {command.duration_s!r}")
            return still_result(command.duration_s)
        raise UserInputError("command", f"a face command, got {command!r}")

    def _tsr(self, j: int) -> TsrRig:
        if not 0 <= j < len(self.rigs):
            raise UserInputError("tsr", f"an index in [0, {len(self.rigs)}), got {j!r}")
        return self.rigs[j]

    def _advance(self, cmd: AdvanceSupport, record: bool, record_every: int) -> MoveResult:
        rig = self._tsr(cmd.tsr)
        drive = rig.tsr.drive
        pressure = cmd.pressure_pa
        if pressure is None:
            pressure = (
                drive.support_1_pressure_pa if cmd.support == 1 else drive.support_2_pressure_pa
            )
        res = rig.drive(
            self.space,
            self.dt_s,
            cmd.support,
            cmd.stroke_m,
            pressure,
            record=record,
            record_every=record_every,
        )
        part = rig.part(cmd.support)
        trace = None
        if res.trace is not None:
            tr = res.trace
            xy = np.stack([tr.x_m, np.full_like(tr.x_m, part.body.position.y)], axis=2)
            vel = np.stack([tr.v_m_s, np.zeros_like(tr.v_m_s)], axis=2)
            empty = np.zeros((tr.t_s.size, 0))
            pressures = np.empty((tr.t_s.size, 2))
            pressures[:] = rig.pressure_pa
            pressures[:, cmd.support - 1] = pressure
            trace = FaceTrace(
                tr.t_s,
                xy,
                vel,
                tr.cylinder_force_n[:, None],
                tr.stationary_margin_n[:, None],
                pressures,
                empty,
                empty,
            )
        b1, b2 = rig.bodies
        peak = res.peak_cylinder_force_n
        return MoveResult(
            duration_s=res.duration_s,
            peak_cylinder_force_n=peak,
            peak_total_force_n=peak,
            min_friction_margin_n=res.min_margin_n,
            friction_margin=res.min_margin_n / peak if peak > 0 else math.inf,
            stalled=res.stalled,
            slipped=res.slipped,
            slipped_parts=(rig.part(3 - cmd.support).name,) if res.slipped else (),
            bodies=(rig.support_1.name, rig.support_2.name),
            final_xy_m=np.array([tuple(b1.position), tuple(b2.position)]),
            trace=trace,
        )

    def _push(self, cmd: PushConveyor, record: bool, record_every: int) -> MoveResult:
        conv = self.scenario.robots.conveyor
        stroke = cmd.stroke_m
        if not cmd.tsrs:
            raise UserInputError("tsrs", "at least one TSR to push, got none")
        for j in (*cmd.tsrs, *cmd.locked_tsrs):
            self._tsr(j)
        if not (math.isfinite(stroke) and stroke > 0):
            raise UserInputError("stroke_m", f"a push > 0 m, got {stroke!r}")
        start_line = cmd.from_offset_m
        if start_line is None:
            start_line = max(self.push_line_m[j] for j in cmd.tsrs)
        line = start_line + stroke
        # The cylinder's extension is what is left between support 1 and the pan's target.
        s1_x0 = self.layout.support_1_x_m
        reach = max(line - (self.rigs[j].support_1.body.position.x - s1_x0) for j in cmd.tsrs)
        if not (math.isfinite(line) and reach <= conv.push_stroke_m + 1e-9):
            raise UserInputError(
                "stroke_m",
                f"a push that keeps the push cylinders within {conv.push_stroke_m} m "
                f"(push-cylinder stroke): the pans would need {reach:.4g} m, "
                f"from offset {start_line!r} by {stroke!r}",
            )
        duration = stroke / conv.push_speed_m_per_s
        self._cold_push(self.push_window(cmd.tsrs))
        # The end zones go with the face-end TSRs, pushed by their end supports.
        sides = {side for side, j in ((0, 0), (1, len(self.rigs) - 1)) if j in cmd.tsrs}
        end_goals = {
            ram: min(line, self._reach_m(ram))
            for ram, support in self.end_rams.items()
            if self.layout.end_support_side[support] in sides
        }
        pushed_pans = sorted(
            {int(self.layout.tsr_pan[j]) for j in cmd.tsrs} | {self._ram_pan[r] for r in end_goals}
        )
        window = self.push_window(cmd.tsrs)
        lo, hi = window.start, window.stop
        for j in cmd.locked_tsrs:
            if not lo <= int(self.layout.tsr_pan[j]) < hi:
                raise UserInputError(
                    "locked_tsrs", f"TSRs whose pans are within the push, got {j!r}"
                )
        # A locked TSR holds its pan (cylinder and guide) where it lies: the push stops there.
        locked = [int(self.layout.tsr_pan[j]) for j in cmd.locked_tsrs]
        if set(locked) & set(range(pushed_pans[0], pushed_pans[-1] + 1)):
            raise UserInputError("locked_tsrs", f"TSRs whose pans are not pushed, got {locked!r}")
        lo = max([lo, *(p + 1 for p in locked if p < pushed_pans[0])])
        hi = min([hi, *(p for p in locked if p > pushed_pans[-1])])
        window = range(lo, hi)
        space = self.space
        space.iterations = _PUSH_ITERATIONS
        pans = self.pans[lo:hi]
        space.add(*pans)
        held: list[FrictionPart] = []
        rams: list[pymunk.PinJoint] = []
        ends: list[pymunk.Body] = []
        driven: list[tuple[pymunk.PinJoint, list[float]]] = []
        n = math.ceil(duration / self.dt_s - 1e-9)
        profile = drive_profile(1.0, duration, min(_PUSH_RAMP_S, duration / 2))
        share = profile(self.dt_s * np.arange(1, n + 1))[0]  # 0 → 1 along the push
        goals = {self.push_rams[j]: line for j in cmd.tsrs} | end_goals
        goals |= self._bend_goals_m(set(goals), pushed_pans, window, line)
        for ram, goal in goals.items():
            ram.max_force = conv.push_force_n
            start = ram.distance = _pin_length(ram)
            target = max(start, _ram_length_to_m(ram, self.layout.conveyor_x_m + goal))
            driven.append((ram, (start + (target - start) * share).tolist()))
            rams.append(ram)
            if ram in self.end_rams:
                if ram.a not in ends:
                    ends.append(ram.a)
                continue
            part = self.rigs[self._ram_tsr[ram]].support_1
            part.hold(space)
            held.append(part)
        space.add(*ends)
        guides = [self.push_guides[j] for j in cmd.tsrs]
        rams_and_guides = [*rams, *guides]
        # Gauss-Seidel order: rams, then outwards from the pushed pans, edges last.
        space.add(*rams_and_guides)
        for i in range(pushed_pans[0], pushed_pans[-1] + 1):
            space.add(*self.pan_friction[i])
            if i < pushed_pans[-1]:
                space.add(*self.pan_joints[i])
        left, right = pushed_pans[0] - 1, pushed_pans[-1] + 1
        while left >= lo or right < hi:
            if left >= lo:
                space.add(*self.pan_joints[left], *self.pan_friction[left])
                left -= 1
            if right < hi:
                space.add(*self.pan_joints[right - 1], *self.pan_friction[right])
                right += 1
        edges = self._chain_edges(lo, hi)
        space.add(*edges)
        result = self._step(
            driven=driven,
            cylinders=rams,
            moving_parts=[],
            held=held,
            bodies=[*pans, *(p.body for p in held)],
            names=[*(f"pan{i}" for i in range(lo, hi)), *(p.name for p in held)],
            pans=self.pans[max(0, lo - 1) : hi + 1],  # with the pans held outside
            record=record,
            record_every=record_every,
            substeps=_PUSH_SUBSTEPS,
            accurate_above_n=self._accurate_push_n,
        )
        space.remove(*edges, *rams_and_guides, *ends)
        for p in held:
            p.leave(space)
        for i in range(lo, hi - 1):
            space.remove(*self.pan_joints[i])
        for i in range(lo, hi):
            space.remove(self.pans[i], *self.pan_friction[i])
            self.pans[i].velocity = (0.0, 0.0)
            self.pans[i].angular_velocity = 0.0
            self.pan_friction[i][0].a.position = self.pans[i].position
        space.iterations = SOLVER_ITERATIONS
        if not result.stalled:  # a stalled push leaves the line where it was
            for j in cmd.tsrs:
                self.push_line_m[j] = line
        return result

    def push_window(self, tsrs: tuple[int, ...]) -> range:
        """Indices of the pans a push by ``tsrs`` steps: one S-bend and two pans either side."""
        pans = [int(self.layout.tsr_pan[j]) for j in tsrs]
        return range(
            max(0, min(pans) - self._window), min(len(self.pans), max(pans) + self._window + 1)
        )

    def _bend_goals_m(
        self, pushed: set[pymunk.PinJoint], pushed_pans: list[int], window: range, line_m: float
    ) -> dict[pymunk.PinJoint, float]:
        """Offsets the other push cylinders in ``window`` bring their pans to: the S-bend.

        On each side of the pushed pans the bend is planned as the tent of
        :func:`sbend_joint_drops_m` from the new line down to the joint where the chain
        leaves the window (at a locked TSR's pan, or the chain's end), leaning to meet
        the pan beyond, at most ``_BEND_ARTICULATION`` of the limit per joint. A
        cylinder whose pan lies on or ahead of that plan floats, and none reaches past
        its stroke. A bend laid by its own cylinders moves each pan against its own
        friction; dragged by the pushed pans alone, its joints reach the limit next to
        them and the rest of it turns as one lever.
        """
        lay = self.layout
        length, half = lay.pan_length_m, lay.pan_length_m / 2
        cap = _BEND_ARTICULATION * self.alpha_rad
        goals: dict[pymunk.PinJoint, float] = {}
        for first, edge, sign in (
            (pushed_pans[0], window.start, -1.0),
            (pushed_pans[-1], window.stop - 1, 1.0),
        ):
            n = abs(first - edge)
            joint_y = self.pans[first].position.y + sign * (half + length * np.arange(n + 1))
            leave = self.pans[edge].local_to_world((0, sign * half)).x - lay.conveyor_x_m
            beyond = edge + int(sign)
            turn = sign * self.pans[beyond].angle if 0 <= beyond < len(self.pans) else 0.0
            drops = sbend_joint_drops_m(n, length, line_m - leave, cap, turn)
            plan = line_m - np.maximum(drops, 0.0)  # never ahead of the new line
            if sign < 0:
                joint_y, plan = joint_y[::-1], plan[::-1]
            for ram, pan in self._ram_pan.items():
                if ram in pushed or pan == first or not min(first, edge) <= pan <= max(first, edge):
                    continue
                anchor = ram.b.local_to_world(ram.anchor_b)
                goal = min(float(np.interp(anchor.y, joint_y, plan)), self._reach_m(ram))
                if goal > anchor.x - lay.conveyor_x_m + _BEND_MIN_PUSH_M:
                    goals[ram] = goal
        return goals

    def _reach_m(self, ram: pymunk.PinJoint) -> float:
        """Offset in m a push cylinder can bring its pan to: its base's advance plus stroke."""
        advance = ram.a.position.x - self.layout.support_1_x_m  # support 1, or end support
        return advance + self.scenario.robots.conveyor.push_stroke_m

    def _chain_edges(self, lo: int, hi: int) -> list[pymunk.Constraint]:
        """Hold the chain's ends within a push across the face, free along it, limited in yaw."""
        static = self.space.static_body
        half = self.layout.pan_length_m / 2
        limit = _LIMIT_INSET * self.alpha_rad
        edges: list[pymunk.Constraint] = []
        for inside, outside, end in ((lo, lo - 1, -half), (hi - 1, hi, half)):
            if not 0 <= outside < len(self.pans):
                continue
            edge = self.pans[inside]
            hinge = edge.local_to_world((0, end))
            groove = pymunk.GrooveJoint(
                static, edge, (hinge.x, hinge.y - half), (hinge.x, hinge.y + half), (0, end)
            )
            out = self.pans[outside].angle
            yaw = pymunk.RotaryLimitJoint(static, edge, out - limit, out + limit)
            yaw.max_bias = _LIMIT_MAX_BIAS_RAD_S
            edges += [groove, yaw]
        return edges

    def _pull(self, cmd: PullPlatform, record: bool, record_every: int) -> MoveResult:
        lay = self.layout
        if not 0 <= cmd.section < lay.n_sections:
            raise UserInputError(
                "section", f"an index in [0, {lay.n_sections}), got {cmd.section!r}"
            )
        if not (math.isfinite(cmd.stroke_m) and cmd.stroke_m > 0):
            raise UserInputError("stroke_m", f"a pull > 0 m, got {cmd.stroke_m!r}")
        tsr = self.scenario.robots.tsr
        plat_params = self.scenario.robots.platform
        platform = self.platforms[cmd.section]
        space = self.space
        group = [self.rigs[j] for j in lay.tsrs_of_section(cmd.section)]
        held: list[FrictionPart] = []
        rams = []
        for rig in group:
            rig.support_1.hold(space)
            rig.support_2.hold(space)
            held += [rig.support_1, rig.support_2]
            rig.cylinder = cold(rig.cylinder)
            rig.cylinder.max_force = tsr.thrust_limit_n / tsr.area_ratio
            rig.cylinder.distance = _pin_length(rig.cylinder)
            rams.append(rig.cylinder)
        platform.drive(space)
        platform.body.angular_velocity = 0.0
        for j in lay.tsrs_of_section(cmd.section):
            self.pull_rams[j] = cold(self.pull_rams[j])
        pulls = [self.pull_rams[j] for j in lay.tsrs_of_section(cmd.section)]
        duration = plat_params.pull_duration_s
        ramp = min(tsr.drive.ramp_s, duration / 2)
        profile = drive_profile(cmd.stroke_m, duration, ramp)
        x = profile(self.dt_s * np.arange(1, math.ceil(duration / self.dt_s - 1e-9) + 1))[0]
        driven = []
        for pin in pulls:
            pin.max_force = tsr.thrust_limit_n / tsr.area_ratio
            driven.append((pin, (_pin_length(pin) - x).tolist()))
        space.add(*pulls, *rams)
        result = self._step(
            driven=driven,
            cylinders=pulls,
            moving_parts=[platform],
            held=held,
            bodies=[platform.body, *(p.body for p in held)],
            names=[platform.name, *(p.name for p in held)],
            pans=[],
            record=record,
            record_every=record_every,
            group_margin=True,
        )
        space.remove(*pulls, *rams)
        platform.leave(space)
        platform.body.angular_velocity = 0.0
        for p in held:
            p.leave(space)
        return result

    def _move_cutter(self, cmd: MoveCutter) -> MoveResult:
        if not (math.isfinite(cmd.y_m) and 0.0 <= cmd.y_m <= self.layout.face_length_m):
            raise UserInputError(
                "y_m", f"a position on the face [0, {self.layout.face_length_m}] m, got {cmd.y_m!r}"
            )
        cutter = self.scenario.robots.cutter
        speed = (
            cutter.cutting_speed_m_per_min if cmd.cutting else cutter.flit_speed_m_per_min
        ) / 60
        duration = abs(cmd.y_m - self.cutter.position.y) / speed
        self.cutter.position = (self.cutter.position.x, cmd.y_m)
        return still_result(duration, ("cutter",), np.array([tuple(self.cutter.position)]))

    def _end_support(self, cmd: AdvanceEndSupport) -> MoveResult:
        n = self.layout.n_end_supports
        if not 0 <= cmd.index < n:
            raise UserInputError("index", f"an end support in [0, {n}), got {cmd.index!r}")
        if not (math.isfinite(cmd.stroke_m) and cmd.stroke_m > 0):
            raise UserInputError("stroke_m", f"a move > 0 m, got {cmd.stroke_m!r}")
        body = self.end_bodies[cmd.index]
        body.position = (body.position.x + cmd.stroke_m, body.position.y)
        xy = np.array([tuple(body.position)])
        duration = self.scenario.robots.end_supports.move_time_s
        return still_result(duration, (f"end_support{cmd.index}",), xy)

    def _step(
        self,
        driven: list[tuple[pymunk.PinJoint, list[float]]],
        cylinders: list[pymunk.PinJoint],
        moving_parts: list[FrictionPart],
        held: list[FrictionPart],
        bodies: list[pymunk.Body],
        names: list[str],
        pans: list[pymunk.Body],
        record: bool,
        record_every: int = 1,
        substeps: int = 1,
        group_margin: bool = False,
        accurate_above_n: float = math.inf,
    ) -> MoveResult:
        """Step the space along the driven cylinders' targets; watch for stalls and slips.

        Each step of ``dt_s`` is ``substeps`` space steps along a linear share of the
        step's target change. ``group_margin`` counts the set parts' friction together.
        From the step a driven cylinder's force passes ``accurate_above_n`` on, the space
        is solved in ``_ACCURATE_SUBSTEPS`` of ``_ACCURATE_ITERATIONS`` each.
        """
        dt = self.dt_s / substeps
        inv_dt = 1.0 / dt
        n = len(driven[0][1]) if driven else 0
        step, c_space = cp.space_step, cp.space_of(self.space)
        set_distance, impulse, angle = cp.set_pin_distance, cp.impulse, cp.angle
        c_driven = [cp.constraint_of(pin) for pin, _ in driven]
        stall_n = [_STALL_FORCE_FRACTION * pin.max_force for pin, _ in driven]
        c_pivots = [cp.constraint_of(part.pivot) for part in held]
        c_pans = [cp.body_of(pan) for pan in pans]
        limits = [part.breakaway_n for part in held]
        starts = [part.body.position for part in held]
        resisted = [0.0] * len(held)
        saturated = [False] * len(held)
        loaded = [False] * len(held)  # held at rest (hold()), at static friction
        pressures = [self._setting_pressure_pa(part) for part in held]
        previous = [pin.distance for pin, _ in driven]
        fractions = [(s + 1) / substeps for s in range(substeps)]
        along = [0.0] * len(moving_parts)  # the moving parts start at rest
        peak = peak_total = articulation = 0.0
        stalled = False
        rows = n // record_every
        rec = (
            FaceRecorder(rows, len(bodies), len(cylinders), len(held), len(pans))
            if record
            else None
        )
        steps = n
        for k in range(n):
            for i, part in enumerate(held):  # a part that sticks keeps its static friction
                if loaded[i]:
                    part.update_pivot()
            for frac in fractions:
                for i, (_, targets) in enumerate(driven):
                    set_distance(c_driven[i], previous[i] + (targets[k] - previous[i]) * frac)
                for i, part in enumerate(moving_parts):
                    part.apply_friction(1.0, 0.0, along[i])
                step(c_space, dt)
                for i, part in enumerate(moving_parts):
                    along[i] = part.keep_on_drive(1.0, 0.0)
            for i, part in enumerate(held):  # the step's last sub-step
                force = impulse(c_pivots[i]) * inv_dt
                limit = part.pivot_force_n
                loaded[i] = force >= _NEAR_SLIP_FRACTION * limit
                if force > resisted[i]:
                    resisted[i] = force
                    saturated[i] |= force >= _STALL_FORCE_FRACTION * limit
            total = 0.0
            for i, (pin, targets) in enumerate(driven):
                previous[i] = targets[k]
                force = impulse(c_driven[i]) * inv_dt
                total += force
                if force > peak:
                    peak = force
                if force >= stall_n[i]:
                    stalled |= abs(_pin_length(pin) - pin.distance) > _STALL_LAG_M
            if pans:
                angles = [angle(c) for c in c_pans]
                bent = max(abs(b - a) for a, b in zip(angles[:-1], angles[1:], strict=True))
                articulation = max(articulation, bent)
            if peak > accurate_above_n and substeps < _ACCURATE_SUBSTEPS:
                self.space.iterations = _ACCURATE_ITERATIONS
                substeps = _ACCURATE_SUBSTEPS
                dt = self.dt_s / substeps
                inv_dt = 1.0 / dt
                fractions = [(s + 1) / substeps for s in range(substeps)]
            if total > peak_total:
                peak_total = total
            if rec is not None and (k + 1) % record_every == 0:
                rec.write(
                    (k + 1) // record_every - 1,
                    bodies,
                    cylinders,
                    held,
                    limits,
                    pressures,
                    pans,
                    inv_dt,
                    self.layout.conveyor_x_m,
                )
            if stalled:
                steps = k + 1
                break
        for body in bodies:  # pymunk moves positions at the start of the next step
            body.position = body.position + body.velocity * dt
        slipped = tuple(
            sorted(
                part.name
                for part, start, sat in zip(held, starts, saturated, strict=True)
                if sat and (part.body.position - start).length > _SLIP_DISTANCE_M
            )
        )
        for part, start in zip(held, starts, strict=True):
            if part.name not in slipped:  # it stuck: its creep was the solver's residual
                part.body.position = start
        margin_n = min((lim - f for lim, f in zip(limits, resisted, strict=True)), default=math.inf)
        if group_margin:
            margin = sum(limits) / peak_total - 1.0 if peak_total > 0 else math.inf
        else:
            margin = min(
                (lim / f - 1.0 for lim, f in zip(limits, resisted, strict=True) if f > 0),
                default=math.inf,
            )
        return MoveResult(
            duration_s=steps * self.dt_s,
            peak_cylinder_force_n=peak,
            peak_total_force_n=peak_total,
            min_friction_margin_n=margin_n,
            friction_margin=margin,
            stalled=stalled,
            slipped=bool(slipped),
            slipped_parts=slipped,
            bodies=tuple(names),
            final_xy_m=np.array([tuple(b.position) for b in bodies]),
            trace=None
            if rec is None
            else rec.freeze(steps // record_every, self.dt_s * record_every),
            peak_articulation_rad=articulation,
        )

    def _setting_pressure_pa(self, part: FrictionPart) -> float:
        """Base setting pressure of a TSR part; a platform's (weight over its plan area)."""
        for rig in self.rigs:
            if part is rig.support_1:
                return rig.pressure_pa[0]
            if part is rig.support_2:
                return rig.pressure_pa[1]
        return part.normal_n / (self.layout.platform_length_m * self.layout.section_width_m)


def _ram_length_to_m(ram: pymunk.PinJoint, x_m: float) -> float:
    """Push-cylinder length that puts its pan's anchor on the line ``x_m`` (plan x)."""
    support = ram.a.local_to_world(ram.anchor_a)
    anchor = ram.b.local_to_world(ram.anchor_b)
    return math.hypot(x_m - support.x, anchor.y - support.y)


def _pin_length(pin: pymunk.PinJoint) -> float:
    return float((pin.a.local_to_world(pin.anchor_a) - pin.b.local_to_world(pin.anchor_b)).length)

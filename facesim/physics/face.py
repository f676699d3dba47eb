"""The face world in plan view: every TSR, the conveyor, the cutter, platforms, end supports.

Only the bodies a command moves, and the parts that react to it, are put into the
pymunk space for that command; everything else is set and out of the space, so an
idle face costs nothing and a step costs the same on a 15 m and a 200 m face.

- TSRs are :class:`TsrRig` s (two friction parts and their moving cylinders).
- Pans are dynamic bodies joined by PivotJoints with a RotaryLimitJoint (the
  articulation limit), each with floor friction by the pivot idiom. A push brings in
  the pans within two S-bend lengths of the pushed pan plus two; the chain beyond
  them is held where it lies (a fixed hinge and articulation limit at each edge).
- A push cylinder joins each TSR's support 1 to its pan; pulling cylinders join each
  TSR's support 2 to its section's platform, a friction part on the floor.
- The cutter and the end supports are kinematic: they move by whole moves of known
  duration (a traverse at cutting or flitting speed, an end-support move) with no
  small steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from facesim.errors import UserInputError
from facesim.layout import FaceLayout
from facesim.model import drive_profile, floor_max_pressure
from facesim.physics.parts import FrictionPart, make_cylinder
from facesim.physics.tsr import SOLVER_ITERATIONS, TsrRig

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
from facesim.scenario.schema import Scenario

_STALL_FORCE_FRACTION = 0.999
_STALL_LAG_M = 1e-3
_SLIP_SPEED_M_S = 1e-5
_PUSH_RAMP_S = 1.0  # assumed: push cylinders reach their speed in 1 s


@dataclass(frozen=True)
class PushConveyor:
    """Push the conveyor at TSR ``tsr`` by ``stroke_m``; ``locked_tsrs`` keep their rams locked."""

    tsr: int
    stroke_m: float
    locked_tsrs: tuple[int, ...] = ()


@dataclass(frozen=True)
class AdvanceSupport:
    """Advance support 1 or 2 of TSR ``tsr``; ``pressure_pa`` None takes the drive setpoint."""

    tsr: int
    support: int
    stroke_m: float
    pressure_pa: float | None = None


@dataclass(frozen=True)
class PullPlatform:
    """Pull the platform of ``section`` forward by ``stroke_m`` with its TSR group."""

    section: int
    stroke_m: float


@dataclass(frozen=True)
class MoveCutter:
    """Move the cutter along the conveyor to ``y_m``, cutting (slow) or flitting (fast)."""

    y_m: float
    cutting: bool = True


@dataclass(frozen=True)
class AdvanceEndSupport:
    """Advance end support ``index`` by ``stroke_m`` (a fixed-duration move)."""

    index: int
    stroke_m: float


@dataclass(frozen=True)
class Hold:
    """Everything stays set for ``duration_s``."""

    duration_s: float


Command = PushConveyor | AdvanceSupport | PullPlatform | MoveCutter | AdvanceEndSupport | Hold


@dataclass(frozen=True, eq=False)
class FaceTrace:
    """Per-step arrays of one command; row k is the state after step k (SI units).

    ``xy_m``/``v_m_s`` are (steps, bodies, 2) for ``MoveResult.bodies``; cylinder forces
    are per driven cylinder; margins (fs·N − holding force) per held part; pan
    angles and the S-bend offset (pan x minus conveyor line) per pan in the command.
    """

    t_s: np.ndarray
    xy_m: np.ndarray
    v_m_s: np.ndarray
    cylinder_force_n: np.ndarray
    friction_margin_n: np.ndarray
    pan_angle_rad: np.ndarray
    sbend_offset_m: np.ndarray


@dataclass(frozen=True, eq=False)
class MoveResult:
    """Compact outcome of one command."""

    duration_s: float
    peak_cylinder_force_n: float
    min_friction_margin_n: float
    stalled: bool
    slipped: bool
    slipped_parts: tuple[str, ...]
    bodies: tuple[str, ...]
    final_xy_m: np.ndarray
    trace: FaceTrace | None = None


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
            limit = pymunk.RotaryLimitJoint(a, b, -self.alpha_rad, self.alpha_rad)
            joint.collide_bodies = limit.collide_bodies = False
            self.pan_joints.append((joint, limit))
        self.push_rams = []
        for j, rig in enumerate(self.rigs):
            pan = self.pans[int(layout.tsr_pan[j])]
            local_y = float(layout.tsr_y_m[j]) - pan.position.y
            self.push_rams.append(make_cylinder(rig.support_1.body, pan, (0, 0), (0, local_y)))
        plat = robots.platform
        self.platforms = []
        for s, y in enumerate(layout.section_y_centre_m.tolist()):
            mu = plat.floor_friction
            part = FrictionPart(f"platform{s}", plat.mass_kg, layout.platform_x_m, y, mu, mu, 1.0)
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
        self.end_support_x_m = np.full(layout.n_end_supports, layout.support_1_x_m)
        self._window = layout.sbend_min_pans * 2 + 2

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

    def sbend_offset_m(self) -> np.ndarray:
        """Advance of every pan's centre from the initial conveyor line, in m."""
        return self.pan_xy_m()[:, 0] - self.layout.conveyor_x_m

    def platform_x_m(self) -> np.ndarray:
        """x of every platform's centre."""
        return np.array([p.body.position.x for p in self.platforms])

    @property
    def cutter_y_m(self) -> float:
        """Cutter position along the face."""
        return float(self.cutter.position.y)

    # -- commands ---------------------------------------------------------------------------

    def run(self, command: Command, record: bool = False) -> MoveResult:
        """Run ``command`` to completion, stepping only while something moves."""
        if isinstance(command, PushConveyor):
            return self._push(command, record)
        if isinstance(command, AdvanceSupport):
            return self._advance(command, record)
        if isinstance(command, PullPlatform):
            return self._pull(command, record)
        if isinstance(command, MoveCutter):
            return self._move_cutter(command)
        if isinstance(command, AdvanceEndSupport):
            return self._end_support(command)
        if isinstance(command, Hold):
            if not (math.isfinite(command.duration_s) and command.duration_s >= 0):
                raise UserInputError("duration_s", f"a time >= 0 s, got {command.duration_s!r}")
            return _still(command.duration_s)
        raise UserInputError("command", f"a face command, got {command!r}")

    def _tsr(self, j: int) -> TsrRig:
        if not 0 <= j < len(self.rigs):
            raise UserInputError("tsr", f"an index in [0, {len(self.rigs)}), got {j!r}")
        return self.rigs[j]

    def _advance(self, cmd: AdvanceSupport, record: bool) -> MoveResult:
        rig = self._tsr(cmd.tsr)
        drive = rig.tsr.drive
        pressure = cmd.pressure_pa
        if pressure is None:
            pressure = (
                drive.support_1_pressure_pa if cmd.support == 1 else drive.support_2_pressure_pa
            )
        res = rig.drive(self.space, self.dt_s, cmd.support, cmd.stroke_m, pressure, record=record)
        part = rig.part(cmd.support)
        trace = None
        if res.trace is not None:
            tr = res.trace
            xy = np.stack([tr.x_m, np.full_like(tr.x_m, part.body.position.y)], axis=2)
            vel = np.stack([tr.v_m_s, np.zeros_like(tr.v_m_s)], axis=2)
            empty = np.zeros((tr.t_s.size, 0))
            trace = FaceTrace(
                tr.t_s,
                xy,
                vel,
                tr.cylinder_force_n[:, None],
                tr.stationary_margin_n[:, None],
                empty,
                empty,
            )
        b1, b2 = rig.bodies
        return MoveResult(
            duration_s=res.duration_s,
            peak_cylinder_force_n=res.peak_cylinder_force_n,
            min_friction_margin_n=res.min_margin_n,
            stalled=res.stalled,
            slipped=res.slipped,
            slipped_parts=(rig.part(3 - cmd.support).name,) if res.slipped else (),
            bodies=(rig.support_1.name, rig.support_2.name),
            final_xy_m=np.array([tuple(b1.position), tuple(b2.position)]),
            trace=trace,
        )

    def _push(self, cmd: PushConveyor, record: bool) -> MoveResult:
        conv = self.scenario.robots.conveyor
        self._tsr(cmd.tsr)  # validates the index
        stroke = cmd.stroke_m
        if not (math.isfinite(stroke) and 0 < stroke <= conv.push_stroke_m):
            raise UserInputError(
                "stroke_m",
                f"a push in (0, {conv.push_stroke_m}] m (push-cylinder stroke), got {stroke!r}",
            )
        pan_index = int(self.layout.tsr_pan[cmd.tsr])
        lo = max(0, pan_index - self._window)
        hi = min(len(self.pans), pan_index + self._window + 1)
        space = self.space
        static = space.static_body
        pans = self.pans[lo:hi]
        extra: list[pymunk.Constraint] = []
        for i in range(lo, hi):
            space.add(self.pans[i], *self.pan_friction[i])
        for i in range(lo, hi - 1):
            space.add(*self.pan_joints[i])
        half = self.layout.pan_length_m / 2
        if lo > 0:
            edge = self.pans[lo]
            extra.append(
                pymunk.PivotJoint(static, edge, edge.local_to_world((0, -half)), (0, -half))
            )
            out = self.pans[lo - 1].angle
            extra.append(
                pymunk.RotaryLimitJoint(static, edge, out - self.alpha_rad, out + self.alpha_rad)
            )
        if hi < len(self.pans):
            edge = self.pans[hi - 1]
            extra.append(pymunk.PivotJoint(static, edge, edge.local_to_world((0, half)), (0, half)))
            out = self.pans[hi].angle
            extra.append(
                pymunk.RotaryLimitJoint(static, edge, out - self.alpha_rad, out + self.alpha_rad)
            )
        space.add(*extra)
        duration = stroke / conv.push_speed_m_per_s + min(
            _PUSH_RAMP_S, stroke / conv.push_speed_m_per_s
        )
        profile = drive_profile(
            stroke, duration, min(_PUSH_RAMP_S, stroke / conv.push_speed_m_per_s)
        )
        ram = self.push_rams[cmd.tsr]
        ram.max_force = conv.push_force_n
        held: list[FrictionPart] = []
        rams = [ram]
        for j in (cmd.tsr, *cmd.locked_tsrs):
            other = self._tsr(j)
            if not lo <= int(self.layout.tsr_pan[j]) < hi:
                raise UserInputError(
                    "locked_tsrs", f"TSRs whose pans are within the push, got {j!r}"
                )
            other.support_1.hold(space)
            held.append(other.support_1)
            if j != cmd.tsr:
                lock = self.push_rams[j]
                lock.max_force = conv.push_force_n
                lock.distance = _pin_length(lock)
                rams.append(lock)
        ram_start = _pin_length(ram)
        for r in rams:
            space.add(r)
        targets = (
            ram_start
            + profile(self.dt_s * np.arange(1, math.ceil(duration / self.dt_s - 1e-9) + 1))[0]
        )
        result = self._step(
            driven=[(ram, targets.tolist())],
            cylinders=rams,
            moving_parts=[],
            held=held,
            bodies=[*pans, *(p.body for p in held)],
            names=[*(f"pan{i}" for i in range(lo, hi)), *(p.name for p in held)],
            pans=pans,
            record=record,
        )
        for r in rams:
            space.remove(r)
        for p in held:
            p.leave(space)
        space.remove(*extra)
        for i in range(lo, hi - 1):
            space.remove(*self.pan_joints[i])
        for i in range(lo, hi):
            space.remove(self.pans[i], *self.pan_friction[i])
            self.pans[i].velocity = (0.0, 0.0)
            self.pans[i].angular_velocity = 0.0
            self.pan_friction[i][0].a.position = self.pans[i].position
        return result

    def _pull(self, cmd: PullPlatform, record: bool) -> MoveResult:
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
            rig.cylinder.max_force = tsr.thrust_limit_n / tsr.area_ratio
            rig.cylinder.distance = _pin_length(rig.cylinder)
            rams.append(rig.cylinder)
        platform.drive(space)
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
        )
        space.remove(*pulls, *rams)
        platform.leave(space)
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
        return _still(duration, ("cutter",), np.array([tuple(self.cutter.position)]))

    def _end_support(self, cmd: AdvanceEndSupport) -> MoveResult:
        n = self.layout.n_end_supports
        if not 0 <= cmd.index < n:
            raise UserInputError("index", f"an end support in [0, {n}), got {cmd.index!r}")
        if not (math.isfinite(cmd.stroke_m) and cmd.stroke_m > 0):
            raise UserInputError("stroke_m", f"a move > 0 m, got {cmd.stroke_m!r}")
        self.end_support_x_m[cmd.index] += cmd.stroke_m
        y = float(self.layout.end_support_y_centre_m[cmd.index])
        xy = np.array([[self.end_support_x_m[cmd.index], y]])
        duration = self.scenario.robots.end_supports.move_time_s
        return _still(duration, (f"end_support{cmd.index}",), xy)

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
    ) -> MoveResult:
        """Step the space along the driven cylinders' targets; watch for stalls and slips."""
        dt = self.dt_s
        inv_dt = 1.0 / dt
        n = len(driven[0][1])
        step = self.space.step
        limits = [fs.breakaway_n for fs in held]
        peak = 0.0
        min_margin = math.inf
        stalled = False
        slipped: set[str] = set()
        rec = (
            _FaceRecorder(n, len(bodies), len(cylinders), len(held), len(pans)) if record else None
        )
        steps = n
        for k in range(n):
            for pin, targets in driven:
                pin.distance = targets[k]
            for part in moving_parts:
                part.apply_friction(1.0, 0.0)
            for part in held:
                part.update_pivot()
            step(dt)
            for part in moving_parts:
                part.stop_reversal(1.0, 0.0)
            for pin, _ in driven:
                force = pin.impulse * inv_dt
                if force > peak:
                    peak = force
                if force >= _STALL_FORCE_FRACTION * pin.max_force and (
                    abs(_pin_length(pin) - pin.distance) > _STALL_LAG_M
                ):
                    stalled = True
            for part, limit in zip(held, limits, strict=True):
                margin = limit - part.pivot.impulse * inv_dt
                if margin < min_margin:
                    min_margin = margin
                if part.speed_m_s() > _SLIP_SPEED_M_S:
                    slipped.add(part.name)
            if rec is not None:
                rec.write(
                    k, bodies, cylinders, held, limits, pans, inv_dt, self.layout.conveyor_x_m
                )
            if stalled:
                steps = k + 1
                break
        for body in bodies:  # pymunk moves positions at the start of the next step
            body.position = body.position + body.velocity * dt
        return MoveResult(
            duration_s=steps * dt,
            peak_cylinder_force_n=peak,
            min_friction_margin_n=min_margin,
            stalled=stalled,
            slipped=bool(slipped),
            slipped_parts=tuple(sorted(slipped)),
            bodies=tuple(names),
            final_xy_m=np.array([tuple(b.position) for b in bodies]),
            trace=None if rec is None else rec.freeze(steps, dt),
        )


def _pin_length(pin: pymunk.PinJoint) -> float:
    return float((pin.a.local_to_world(pin.anchor_a) - pin.b.local_to_world(pin.anchor_b)).length)


def _still(
    duration_s: float, names: tuple[str, ...] = (), xy: np.ndarray | None = None
) -> MoveResult:
    return MoveResult(
        duration_s=float(duration_s),
        peak_cylinder_force_n=0.0,
        min_friction_margin_n=math.inf,
        stalled=False,
        slipped=False,
        slipped_parts=(),
        bodies=names,
        final_xy_m=np.zeros((0, 2)) if xy is None else xy,
    )


class _FaceRecorder:
    """Preallocated per-step arrays of one face command."""

    def __init__(self, n: int, n_bodies: int, n_cyl: int, n_held: int, n_pans: int) -> None:
        self.xy = np.zeros((n, n_bodies, 2))
        self.v = np.zeros((n, n_bodies, 2))
        self.force = np.zeros((n, n_cyl))
        self.margin = np.zeros((n, n_held))
        self.angle = np.zeros((n, n_pans))
        self.offset = np.zeros((n, n_pans))

    def write(
        self,
        k: int,
        bodies: list[pymunk.Body],
        cylinders: list[pymunk.PinJoint],
        held: list[FrictionPart],
        limits: list[float],
        pans: list[pymunk.Body],
        inv_dt: float,
        conveyor_x_m: float,
    ) -> None:
        self.xy[k] = [tuple(b.position) for b in bodies]
        self.v[k] = [tuple(b.velocity) for b in bodies]
        self.force[k] = [c.impulse * inv_dt for c in cylinders]
        self.margin[k] = [
            lim - p.pivot.impulse * inv_dt for p, lim in zip(held, limits, strict=True)
        ]
        self.angle[k] = [p.angle for p in pans]
        self.offset[k] = [p.position.x - conveyor_x_m for p in pans]

    def freeze(self, steps: int, dt: float) -> FaceTrace:
        return FaceTrace(
            t_s=dt * np.arange(1, steps + 1),
            xy_m=self.xy[:steps],
            v_m_s=self.v[:steps],
            cylinder_force_n=self.force[:steps],
            friction_margin_n=self.margin[:steps],
            pan_angle_rad=self.angle[:steps],
            sbend_offset_m=self.offset[:steps],
        )

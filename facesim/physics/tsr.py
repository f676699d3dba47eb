"""One TSR in plan view: its two parts, the moving cylinders, drives and force ramps.

x is the advance direction, y runs along the face, gravity is 0. Support 1 (front)
and support 2 (rear) are :class:`FrictionPart` bodies with 2 m wide footprints whose
lengths come from the areas; the moving cylinders are one pin between the parts
whose length follows the commanded stroke, with max force = thrust (push) or
thrust / area ratio (pull). Each part's base setting pressure is state.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import pymunk

from facesim.errors import UserInputError
from facesim.model import DriveProfile, drive_profile, floor_max_pressure, loads
from facesim.physics import chipmunk as cp
from facesim.physics.parts import (
    FrictionPart,
    check_pressure,
    cold,
    make_cylinder,
    tsr_normal_force_n,
)
from facesim.scenario.schema import FloorRock, TsrRobotParams

_STALL_FORCE_FRACTION = 0.999
_STALL_LAG_M = 1e-4
_BREAKAWAY_SLIDE_M = 1e-3
_SLIP_SPEED_M_S = 1e-5
SOLVER_ITERATIONS = 40  # a pin between a driven and a held part converges geometrically


@dataclass(frozen=True, eq=False)
class TsrTrace:
    """Per-step arrays of one TSR command (SI units); row k is the state after step k.

    ``stationary_friction_n`` is the friction force on the stationary part (its
    holding force while stuck), ``stationary_margin_n`` = fs·N − cylinder force, and
    ``slip`` is True on steps where the stationary part slides. Pressures are the
    specific pressures in Pa, columns (support 1, support 2).
    """

    t_s: np.ndarray
    x_m: np.ndarray
    v_m_s: np.ndarray
    cylinder_force_n: np.ndarray
    stationary_friction_n: np.ndarray
    stationary_margin_n: np.ndarray
    roof_pressure_pa: np.ndarray
    floor_pressure_pa: np.ndarray
    slip: np.ndarray


@dataclass(frozen=True, eq=False)
class DriveResult:
    """Outcome of a drive: which part moved, how far, and whether it stalled or slipped."""

    support: int
    stroke_m: float
    travel_m: float
    duration_s: float
    peak_cylinder_force_n: float
    min_margin_n: float
    stalled: bool
    slipped: bool
    trace: TsrTrace | None


@dataclass(frozen=True, eq=False)
class RampResult:
    """Outcome of a force ramp: the first part to break away and the force it took."""

    first_mover: int | None
    breakaway_force_n: float
    trace: TsrTrace


@dataclass(frozen=True, eq=False)
class _Replay:
    """What a drive left: its result and where its two parts stopped (plan x)."""

    result: DriveResult
    support_1_x_m: float
    support_2_x_m: float


class DriveMemo:
    """The last drives stepped by rigs that share their parameters, to replay bit for bit.

    A drive steps its rig's two parts, its cylinder and the stationary part's pivot,
    started at rest and cold, in a space that holds nothing else; both parts lie on
    one line along x, so no step depends on where along the face the TSR stands
    (every difference in y is exactly zero). Its outcome is then a function of the
    key :meth:`TsrRig.drive` forms: the parts' plan x, pressures and friction, the
    cylinder's force, the stroke and profile, the step and the solver's iterations.
    In a cycle every TSR makes the same drives from the same advances, so each kind
    is stepped once and replayed. Holds the last ``size`` drives.
    """

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self._replays: OrderedDict[tuple, _Replay] = OrderedDict()

    def get(self, key: tuple) -> _Replay | None:
        """The replay of the drive stepped with ``key``, if it is held."""
        replay = self._replays.get(key)
        if replay is not None:
            self._replays.move_to_end(key)
        return replay

    def put(self, key: tuple, replay: _Replay) -> None:
        """Hold ``replay`` under ``key``, dropping the oldest drive past ``size``."""
        self._replays[key] = replay
        if len(self._replays) > self.size:
            self._replays.popitem(last=False)


class TsrRig:
    """The bodies, cylinder and pressures of one TSR, independent of any space.

    Args:
        tsr: the TSR's parameters.
        name: label of the TSR in reports.
        y_m: plan position along the face.
        x1_m, x2_m: plan x of the centres of support 1 and support 2 (x1 > x2).
        p_max_pa: floor limit on every base pressure.
        memo: drives of rigs with the same ``tsr`` to replay (None: every drive is stepped).
    """

    def __init__(
        self,
        tsr: TsrRobotParams,
        name: str,
        y_m: float,
        x1_m: float,
        x2_m: float,
        p_max_pa: float,
        memo: DriveMemo | None = None,
    ) -> None:
        m = tsr.model
        self.tsr = tsr
        self.name = name
        self.memo = memo
        self.p_max_pa = p_max_pa
        self.support_1 = FrictionPart(f"{name}.support_1", m.m1, x1_m, y_m, m.fs, m.fd, m.v_st)
        self.support_2 = FrictionPart(f"{name}.support_2", m.m2, x2_m, y_m, m.fs, m.fd, m.v_st)
        self.cylinder = make_cylinder(self.support_2.body, self.support_1.body, (0, 0), (0, 0))
        self.closed_length_m = x1_m - x2_m
        self.pressure_pa = [0.0, 0.0]
        self.cylinder_factor = 1.0  # fraction of the moving cylinders' force left (a stall)
        stable = tsr.drive.stable_pressure_pa
        self.set_pressure(1, stable)
        self.set_pressure(2, stable)

    def part(self, support: int) -> FrictionPart:
        """Support 1 or support 2."""
        return self.support_1 if support == 1 else self.support_2

    def set_pressure(self, support: int, pressure_pa: float) -> None:
        """Set a part's base pressure; raise UserInputError outside [weight/S, p_max]."""
        if support not in (1, 2):
            raise UserInputError("support", f"1 or 2, got {support!r}")
        field = "support_1_pressure_pa" if support == 1 else "support_2_pressure_pa"
        check_pressure(field, self.tsr.model, support, pressure_pa, self.p_max_pa)
        self.pressure_pa[support - 1] = float(pressure_pa)
        self.part(support).normal_n = tsr_normal_force_n(self.tsr.model, support, pressure_pa)

    def specific_pressures_pa(self) -> tuple[np.ndarray, np.ndarray]:
        """(roof, floor) specific pressures in Pa of (support 1, support 2)."""
        m = self.tsr.model
        q1r, q1f = loads(m, 1, self.pressure_pa[0])
        q2r, q2f = loads(m, 2, self.pressure_pa[1])
        return np.array([q1r / m.S11, q2r / m.S21]), np.array([q1f / m.S12, q2f / m.S22])

    @property
    def extension_m(self) -> float:
        """Moving-cylinder extension in m (support 1 ahead of its closed position)."""
        return (
            self.support_1.body.position.x - self.support_2.body.position.x - self.closed_length_m
        )

    @property
    def bodies(self) -> tuple[pymunk.Body, pymunk.Body]:
        """The pymunk bodies of support 1 and support 2."""
        return self.support_1.body, self.support_2.body

    def drive(
        self,
        space: pymunk.Space,
        dt_s: float,
        support: int,
        stroke_m: float,
        pressure_pa: float,
        profile: DriveProfile | None = None,
        stribeck: bool = True,
        record: bool = False,
        record_every: int = 1,
    ) -> DriveResult:
        """Advance ``support`` by ``stroke_m`` along ``profile`` (the §4.4 trapezoid by default).

        The moving part is set at ``pressure_pa`` for the move and back at its own
        pressure afterwards; the stationary part keeps its own. The rig's bodies must
        be out of ``space``; they join it for the move only. Stops early when the
        cylinder stalls. With ``record``, the trace keeps every ``record_every``-th step.
        """
        if support not in (1, 2):
            raise UserInputError("support", f"1 or 2, got {support!r}")
        ext0 = self.extension_m
        ext1 = ext0 + stroke_m if support == 1 else ext0 - stroke_m
        if not (
            math.isfinite(stroke_m) and stroke_m > 0 and -1e-9 <= ext1 <= self.tsr.stroke_m + 1e-9
        ):
            raise UserInputError(
                "stroke_m",
                f"a stroke > 0 m that keeps the moving cylinders within [0, {self.tsr.stroke_m}] m "
                f"(extension now {ext0:.4g} m), got {stroke_m!r}",
            )
        own_pressure = self.pressure_pa[support - 1]
        self.set_pressure(support, pressure_pa)
        drive = self.tsr.drive
        if profile is None:
            profile = drive_profile(stroke_m, drive.duration_s, drive.ramp_s)
        moving, stationary = self.part(support), self.part(3 - support)
        moving.stribeck = stribeck
        stationary.stribeck = stribeck
        key = None
        if self.memo is not None and not record:
            key = self._drive_key(space, dt_s, support, stroke_m, profile)
        replay = None if key is None else self.memo.get(key)
        if replay is None:
            result = self._step_drive(space, dt_s, support, stroke_m, profile, record, record_every)
            if key is not None:
                b1, b2 = self.bodies
                self.memo.put(key, _Replay(result, b1.position.x, b2.position.x))
        else:
            result = replay.result
            ends = (replay.support_1_x_m, replay.support_2_x_m)
            for body, x in zip(self.bodies, ends, strict=True):
                body.position = (x, body.position.y)
        self.set_pressure(support, own_pressure)
        return result

    def _drive_key(
        self,
        space: pymunk.Space,
        dt_s: float,
        support: int,
        stroke_m: float,
        profile: DriveProfile,
    ) -> tuple | None:
        """Everything a drive's steps depend on (see :class:`DriveMemo`), or None if it
        cannot be replayed: the space holds other bodies, or the parts are off one line."""
        b1, b2 = self.bodies
        if space.bodies or space.constraints or b1.position.y != b2.position.y:
            return None
        return (
            b1.position.x,
            b2.position.x,
            support,
            stroke_m,
            profile,
            *self.pressure_pa,
            *((p.fs, p.fd, p.v_st, p.stribeck) for p in (self.support_1, self.support_2)),
            self.cylinder_factor,
            dt_s,
            space.iterations,
        )

    def _step_drive(
        self,
        space: pymunk.Space,
        dt_s: float,
        support: int,
        stroke_m: float,
        profile: DriveProfile,
        record: bool,
        record_every: int,
    ) -> DriveResult:
        """Step a drive of ``support`` along ``profile``, in ``space`` for the move only."""
        ext0 = self.extension_m
        moving, stationary = self.part(support), self.part(3 - support)
        sign = 1.0 if support == 1 else -1.0
        pin = cold(self.cylinder)
        pin.max_force = (
            self.cylinder_factor
            * self.tsr.thrust_limit_n
            * (1.0 if support == 1 else 1.0 / self.tsr.area_ratio)
        )
        n = math.ceil(profile.duration_s / dt_s - 1e-9)
        t = dt_s * np.arange(1, n + 1)
        targets = (self.closed_length_m + ext0 + sign * profile(t)[0]).tolist()
        moving.drive(space)
        stationary.hold(space)
        space.add(pin)
        inv_dt = 1.0 / dt_s
        max_force = pin.max_force
        hold_limit = stationary.breakaway_n
        forces = np.zeros(n)
        trace = _TraceBuffer(n // record_every) if record else None
        slipped = stalled = False
        steps = n
        step, c_space = cp.space_step, cp.space_of(space)
        set_distance, impulse, c_pin = cp.set_pin_distance, cp.impulse, cp.constraint_of(pin)
        b1, b2 = self.bodies
        along = resting = 0.0  # both parts start at rest
        for k in range(n):
            set_distance(c_pin, targets[k])
            moving.apply_friction(1.0, 0.0, along)
            stationary.update_pivot(resting)
            step(c_space, dt_s)
            along = moving.keep_on_drive(1.0, 0.0)
            force = impulse(c_pin) * inv_dt
            resting = stationary.speed_m_s()
            if resting > _SLIP_SPEED_M_S:
                slipped = True
            forces[k] = force
            if trace is not None and (k + 1) % record_every == 0:
                row = (k + 1) // record_every - 1
                trace.write(row, self, stationary, force, hold_limit, slipped, inv_dt)
            if force >= _STALL_FORCE_FRACTION * max_force and (
                abs(b1.position.x - b2.position.x - targets[k]) > _STALL_LAG_M
            ):
                stalled = True
                steps = k + 1
                break
        for body in (b1, b2):  # pymunk moves positions at the start of the next step
            body.position = body.position + body.velocity * dt_s
        travel = abs(self.extension_m - ext0)
        space.remove(pin)
        moving.leave(space)
        stationary.leave(space)
        frozen = (
            None
            if trace is None
            else trace.freeze(steps // record_every, self, dt_s * record_every)
        )
        forces = forces[:steps]
        return DriveResult(
            support=support,
            stroke_m=float(stroke_m),
            travel_m=travel,
            duration_s=steps * dt_s,
            peak_cylinder_force_n=float(forces.max()),
            min_margin_n=float(hold_limit - forces.max()),
            stalled=stalled,
            slipped=slipped,
            trace=frozen,
        )


class _TraceBuffer:
    """Preallocated per-step arrays of one TSR command."""

    def __init__(self, n: int) -> None:
        self.x = np.zeros((n, 2))
        self.v = np.zeros((n, 2))
        self.force = np.zeros(n)
        self.friction = np.zeros(n)
        self.margin = np.zeros(n)
        self.slip = np.zeros(n, dtype=bool)

    def write(
        self,
        k: int,
        rig: TsrRig,
        stationary: FrictionPart,
        force: float,
        hold_limit: float,
        slipped: bool,
        inv_dt: float,
    ) -> None:
        b1, b2 = rig.bodies
        self.x[k] = (b1.position.x, b2.position.x)
        self.v[k] = (b1.velocity.x, b2.velocity.x)
        self.force[k] = force
        self.friction[k] = stationary.pivot.impulse * inv_dt
        self.margin[k] = hold_limit - force
        self.slip[k] = slipped

    def freeze(self, steps: int, rig: TsrRig, dt_s: float) -> TsrTrace:
        roof, floor = rig.specific_pressures_pa()
        return TsrTrace(
            t_s=dt_s * np.arange(1, steps + 1),
            x_m=self.x[:steps],
            v_m_s=self.v[:steps],
            cylinder_force_n=self.force[:steps],
            stationary_friction_n=self.friction[:steps],
            stationary_margin_n=self.margin[:steps],
            roof_pressure_pa=np.broadcast_to(roof, (steps, 2)),
            floor_pressure_pa=np.broadcast_to(floor, (steps, 2)),
            slip=self.slip[:steps],
        )


class TsrWorld:
    """A plan-view pymunk world holding one TSR (issue 3).

    Args:
        tsr: the TSR's parameters.
        dt_s: physics step in s.
        p_max_pa: floor limit on base pressures; by default C·σb of the default floor.
    """

    def __init__(
        self, tsr: TsrRobotParams, dt_s: float = 0.05, p_max_pa: float | None = None
    ) -> None:
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise UserInputError("dt_s", f"a step > 0 s, got {dt_s!r}")
        if p_max_pa is None:
            floor = FloorRock()
            p_max_pa = float(floor_max_pressure(floor.ucs_pa, floor.c))
        self.dt_s = dt_s
        self.space = pymunk.Space()
        self.space.iterations = SOLVER_ITERATIONS
        m = tsr.model
        self.rig = TsrRig(tsr, "tsr", 0.0, 0.0, -(m.S12 + m.S22) / 4.0, p_max_pa)

    def set_pressure(self, support: int, pressure_pa: float) -> None:
        """Set the base setting pressure of support 1 or 2 in Pa."""
        self.rig.set_pressure(support, pressure_pa)

    def drive(
        self,
        support: int,
        stroke_m: float,
        pressure_pa: float,
        profile: DriveProfile | None = None,
        stribeck: bool = True,
        record: bool = True,
    ) -> DriveResult:
        """Advance support 1 or 2 by ``stroke_m`` with the moving part at ``pressure_pa``."""
        return self.rig.drive(
            self.space, self.dt_s, support, stroke_m, pressure_pa, profile, stribeck, record
        )

    def ramp(self, rate_n_per_s: float = 5e3, max_force_n: float | None = None) -> RampResult:
        """Raise the cylinder force slowly from 0 until a part breaks away and slides 1 mm.

        Both parts are set at their own pressures, held by their friction pivots;
        the cylinder pushes them apart with force rate·t, up to ``max_force_n``
        (by default 1.5 × the larger fs·N, beyond the thrust limit as in the paper's
        test). The part whose pivot saturates first slides; which one, and the
        cylinder force on the step it started, are the result. The parts return to
        their positions afterwards: a ramp is an experiment, not a move.
        """
        rig = self.rig
        parts = (rig.support_1, rig.support_2)
        if max_force_n is None:
            max_force_n = 1.5 * max(p.breakaway_n for p in parts)
        limit = max_force_n
        if not (math.isfinite(rate_n_per_s) and rate_n_per_s > 0):
            raise UserInputError("rate_n_per_s", f"a force rate > 0 N/s, got {rate_n_per_s!r}")
        dt = self.dt_s
        inv_dt = 1.0 / dt
        n = math.ceil(limit / rate_n_per_s / dt) + math.ceil(2.0 / dt)
        start = [p.body.position for p in parts]
        for part in parts:
            part.hold(self.space)
        b1, b2 = rig.bodies
        trace = _TraceBuffer(n)
        first: int | None = None
        breakaway = math.nan
        steps = n
        for k in range(n):
            force = min(rate_n_per_s * (k + 1) * dt, limit)
            b1.force = (force, 0.0)
            b2.force = (-force, 0.0)
            rig.support_1.update_pivot()
            rig.support_2.update_pivot()
            self.space.step(dt)
            if first is None:
                if b1.velocity.x > _SLIP_SPEED_M_S:
                    first, breakaway = 1, force
                elif b2.velocity.x < -_SLIP_SPEED_M_S:
                    first, breakaway = 2, force
            stationary = rig.support_2 if first in (None, 1) else rig.support_1
            trace.write(
                k, rig, stationary, force, stationary.breakaway_n, first is not None, inv_dt
            )
            if max(abs(b1.position.x - start[0].x), abs(b2.position.x - start[1].x)) > (
                _BREAKAWAY_SLIDE_M
            ):
                steps = k + 1
                break
        for part, position in zip(parts, start, strict=True):
            part.leave(self.space)
            part.body.position = position
        return RampResult(first, breakaway, trace.freeze(steps, rig, dt))

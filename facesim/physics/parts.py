"""Bodies held by roof and floor friction, and the cylinders between them (pymunk, plan view).

A TSR part (or a platform) pressed between roof and floor is either *set* or *driven*.
A set part carries the top-down friction idiom of pymunk's tank example (see
docs/physics.md): a PivotJoint to the static body with max_bias = 0 and
max_force = f(v)·N (N = Q_roof + Q_floor), so it sticks below fs·N and slips above it,
emergently. A driven part, one that a cylinder moves along a
stroke, has no pivot: its kinetic friction f(v)·N is applied as a force against its
motion. (A friction pivot fighting a stiff cylinder needs thousands of solver
iterations to saturate at a TSR's tiny accelerations; an explicit force is exact.)
Parts not involved in a move are left out of the space and cost nothing.
"""

from __future__ import annotations

import math
from typing import TypeVar

import pymunk

from facesim.errors import UserInputError
from facesim.model import TsrParams, loads
from facesim.physics import chipmunk as cp

_REST_SPEED_M_S = 1e-9
_C = TypeVar("_C", bound=pymunk.Constraint)


class FrictionPart:
    """A dynamic body on roof and floor with its friction pivot (SI units).

    Args:
        name: label used in reports, e.g. ``"tsr3.support_1"``.
        mass_kg: mass of the part.
        x_m, y_m: plan position of its centre.
        fs, fd, v_st: static and dynamic friction coefficients, Stribeck speed in m/s.
    """

    __slots__ = (
        "body",
        "pivot",
        "name",
        "mass_kg",
        "fs",
        "fd",
        "dry_fs",
        "dry_fd",
        "v_st",
        "normal_n",
        "stribeck",
        "held",
        "_pivot_force",
        "_c_body",
    )

    def __init__(
        self, name: str, mass_kg: float, x_m: float, y_m: float, fs: float, fd: float, v_st: float
    ) -> None:
        self.body = pymunk.Body(mass_kg, math.inf)  # a part on roof and floor does not yaw
        self.body.position = (x_m, y_m)
        self._c_body = cp.body_of(self.body)
        ground = pymunk.Body(body_type=pymunk.Body.STATIC)  # roof and floor under this part
        self.pivot = pymunk.PivotJoint(ground, self.body, (0, 0), (0, 0))
        self.pivot.max_bias = 0.0
        self._pivot_force = math.nan  # last max force given to the pivot
        self.held = False
        self.name = name
        self.mass_kg = mass_kg
        self.fs, self.fd, self.v_st = fs, fd, v_st
        self.dry_fs, self.dry_fd = fs, fd
        self.normal_n = 0.0
        self.stribeck = True

    @property
    def breakaway_n(self) -> float:
        """Largest static friction fs·N in N."""
        return self.fs * self.normal_n

    def scale_friction(self, factor: float) -> None:
        """Set fs and fd to ``factor`` times their dry values (a wet floor)."""
        if not (math.isfinite(factor) and factor > 0):
            raise UserInputError("friction_factor", f"a factor > 0, got {factor!r}")
        self.fs, self.fd = factor * self.dry_fs, factor * self.dry_fd

    def friction_coefficient(self, speed_m_s: float) -> float:
        """f(v): Stribeck, or the simplified model's constant fd when Stribeck is off."""
        if self.stribeck:
            return self.fd + (self.fs - self.fd) * math.exp(-((speed_m_s / self.v_st) ** 2))
        return self.fd

    def speed_m_s(self) -> float:
        """Plan speed in m/s."""
        v = cp.velocity(self._c_body)
        return math.hypot(v.x, v.y)

    @property
    def pivot_force_n(self) -> float:
        """The friction pivot's max force in N as last set (read without a pymunk call)."""
        return self._pivot_force

    def update_pivot(self, speed_m_s: float | None = None) -> float:
        """Set the friction pivot's max force to f(v)·N for the next step; return it in N.

        ``speed_m_s`` is the part's speed if the caller has read it already.
        """
        if speed_m_s is None:
            speed_m_s = self.speed_m_s()
        force = self.friction_coefficient(speed_m_s) * self.normal_n
        if force != self._pivot_force:  # a part at rest keeps fs·N: skip the C call
            cp.set_max_force(cp.constraint_of(self.pivot), force)
            self._pivot_force = force
        return force

    def apply_friction(self, dir_x: float, dir_y: float, along: float | None = None) -> float:
        """Apply kinetic friction against the motion along the unit drive (dir_x, dir_y).

        A driven part slides along its drive only (see :meth:`keep_on_drive`), so its
        friction acts along the drive: against the motion, or against the drive at rest.
        ``along`` is its velocity along the drive if the caller has it already.
        """
        if along is None:
            v = cp.velocity(self._c_body)
            along = v.x * dir_x + v.y * dir_y
        force = self.friction_coefficient(abs(along)) * self.normal_n
        sign = 1.0 if along < -_REST_SPEED_M_S else -1.0
        cp.set_force(self._c_body, (sign * force * dir_x, sign * force * dir_y))
        return force

    def keep_on_drive(self, dir_x: float, dir_y: float) -> float:
        """Keep only the forward velocity along the unit drive (dir_x, dir_y); return it.

        Friction cannot drive a part backwards; across the drive the part's static
        friction (fs·N, hundreds of kN) holds it against the cylinder's tiny lateral
        component. An explicit friction force across the drive, whose direction follows
        a velocity of solver residuals, would make the part oscillate sideways.
        """
        v = cp.velocity(self._c_body)
        vx, vy = v.x, v.y
        along = vx * dir_x + vy * dir_y
        if along < 0.0:
            along = 0.0
        elif vx == along * dir_x and vy == along * dir_y:
            return along  # already forward along the drive: skip the C call
        cp.set_velocity(self._c_body, (along * dir_x, along * dir_y))
        return along

    def hold(self, space: pymunk.Space) -> None:
        """Put the part in ``space`` as set: at rest, held by a cold friction pivot."""
        b = self.body
        b.velocity = (0.0, 0.0)
        b.force = (0.0, 0.0)
        cold(self.pivot)
        self.pivot.a.position = b.position
        self.update_pivot(0.0)
        space.add(b, self.pivot)
        self.held = True

    def drive(self, space: pymunk.Space) -> None:
        """Put the part in ``space`` as driven: at rest, with no pivot."""
        b = self.body
        b.velocity = (0.0, 0.0)
        b.force = (0.0, 0.0)
        space.add(b)

    def leave(self, space: pymunk.Space) -> None:
        """Take the part (and its pivot, if held) out of ``space``; it is set where it stopped."""
        if self.held:
            space.remove(self.pivot)
            self.held = False
        self.body.velocity = (0.0, 0.0)
        space.remove(self.body)


def tsr_normal_force_n(model: TsrParams, support: int, pressure_pa: float) -> float:
    """N = Q_roof + Q_floor in N of a support set at base pressure ``pressure_pa``."""
    q_roof, q_floor = loads(model, support, pressure_pa)
    return float(q_roof) + float(q_floor)


def check_pressure(
    field: str, model: TsrParams, support: int, pressure_pa: float, p_max_pa: float
) -> None:
    """Raise UserInputError unless weight/S_floor <= pressure_pa <= p_max_pa."""
    s_floor = model.S12 if support == 1 else model.S22
    weight = model.G1 if support == 1 else model.G2
    low = weight / s_floor
    if not (math.isfinite(pressure_pa) and low <= pressure_pa <= p_max_pa):
        raise UserInputError(
            field,
            f"a base pressure in [{low:.6g}, {p_max_pa:.6g}] Pa (own weight over the base "
            f"area up to the floor limit p_max), got {pressure_pa!r}",
        )


def cold(constraint: _C) -> _C:
    """``constraint`` (same bodies, anchors and limits) with no impulse carried: started
    cold in place (:func:`facesim.physics.chipmunk.start_cold`); it is returned.

    Chipmunk warm-starts every constraint from the impulse it accumulated on the last
    step it took part in, scaled by the ratio of the new step to the space's last one.
    A constraint re-added for a new move would so start with a kick from an old move
    (a platform pull's tension, for one), doubled after a push's half-length sub-steps:
    that kick, not the load, drove support 1's first drive step to the 600 kN relief.
    Every move therefore starts its constraints cold, with the bodies at rest.
    """
    cp.start_cold(constraint)
    return constraint


def make_cylinder(
    a: pymunk.Body, b: pymunk.Body, anchor_a: tuple[float, float], anchor_b: tuple[float, float]
) -> pymunk.PinJoint:
    """A hydraulic cylinder from ``a`` to ``b``: a pin whose length follows the stroke exactly."""
    pin = pymunk.PinJoint(a, b, anchor_a, anchor_b)
    pin.error_bias = 0.0  # reach the commanded length within one step
    pin.collide_bodies = False
    return pin


def pin_length(pin: pymunk.PinJoint) -> float:
    """Distance in m between a pin's two anchors, as the bodies lie."""
    return float((pin.a.local_to_world(pin.anchor_a) - pin.b.local_to_world(pin.anchor_b)).length)

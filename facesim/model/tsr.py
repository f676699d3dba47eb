"""The paper's TSR statics, Stribeck friction and pressure windows (the paper, Eq. 1–14).

Every function is pure and broadcasts over numpy arrays: pass arrays of floor
pressures, velocities, accelerations or supports to evaluate many cases at once.
All quantities are SI (N, Pa, m, s, kg).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from facesim.model.checks import as_finite, check_non_negative, check_positive, check_support
from facesim.model.params import TsrParams


def _scalar_or_array(x: np.ndarray) -> np.ndarray | float:
    return float(x) if np.ndim(x) == 0 else x


def stribeck(v: ArrayLike, fs: ArrayLike, fd: ArrayLike, v_st: ArrayLike) -> np.ndarray | float:
    """Stribeck friction coefficient f(v) = fd + (fs − fd)·exp(−(v/v_st)²)."""
    v = as_finite("v", v)
    fs = check_positive("fs", fs)
    fd = check_positive("fd", fd)
    v_st = check_positive("v_st", v_st)
    if np.any(fs < fd):
        raise ValueError(f"fs must be >= fd, got fs={fs.tolist()!r} < fd={fd.tolist()!r}")
    return _scalar_or_array(fd + (fs - fd) * np.exp(-((v / v_st) ** 2)))


def _per_support(params: TsrParams, support: ArrayLike) -> dict[str, np.ndarray]:
    """Per-support constants selected by ``support`` (1 or 2), broadcastable."""
    s = check_support(support)
    one = s == 1
    sa = params.sin_alpha()
    return {
        "G": np.where(one, params.G1, params.G2),
        "G_beam": np.where(one, params.G11, params.G21),
        "m": np.where(one, params.m1, params.m2),
        "S_roof": np.where(one, params.S11, params.S21),
        "S_floor": np.where(one, params.S12, params.S22),
        "sin_front": np.where(one, sa[0], sa[2]),
        "sin_rear": np.where(one, sa[1], sa[3]),
        "x_front": np.where(one, params.L1, params.L5),
        "x_rear": np.where(one, params.L3, params.L7),
    }


def loads(
    params: TsrParams, support: ArrayLike, floor_pressure_pa: ArrayLike
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Roof load and floor reaction (Q_roof, Q_floor) in N of a support set at a base pressure.

    Q_floor = P·S_floor and, by vertical balance of the whole support, Q_roof = Q_floor − G.
    """
    c = _per_support(params, support)
    p = check_non_negative("floor_pressure_pa", floor_pressure_pa)
    q_floor = p * c["S_floor"]
    return _scalar_or_array(q_floor - c["G"]), _scalar_or_array(q_floor)


def roof_pressure(
    params: TsrParams, support: ArrayLike, floor_pressure_pa: ArrayLike
) -> np.ndarray | float:
    """Specific pressure on the roof (P11 or P21) in Pa."""
    c = _per_support(params, support)
    q_roof, _ = loads(params, support, floor_pressure_pa)
    return _scalar_or_array(np.asarray(q_roof) / c["S_roof"])


def floor_pressure_for_roof(
    params: TsrParams, support: ArrayLike, roof_pressure_pa: ArrayLike
) -> np.ndarray | float:
    """Inverse of :func:`roof_pressure`: the base pressure that gives a roof pressure."""
    c = _per_support(params, support)
    p = check_non_negative("roof_pressure_pa", roof_pressure_pa)
    return _scalar_or_array((p * c["S_roof"] + c["G"]) / c["S_floor"])


def cylinder_resistance(
    params: TsrParams, support: ArrayLike, floor_pressure_pa: ArrayLike
) -> np.ndarray | float:
    """Working resistance of one support cylinder in N, with equal sharing (paper's F1 = F2).

    F = (Q_roof + G_beam) / (n_cylinders · sin α).
    """
    c = _per_support(params, support)
    q_roof, _ = loads(params, support, floor_pressure_pa)
    return _scalar_or_array(
        (np.asarray(q_roof) + c["G_beam"]) / (params.n_cylinders * c["sin_front"])
    )


def cylinder_moment_split(
    params: TsrParams,
    support: ArrayLike,
    floor_pressure_pa: ArrayLike,
    load_x_m: ArrayLike,
    beam_cog_x_m: ArrayLike,
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Front and rear cylinder resistance per cylinder in N, from the moments of Eq. 2 and 5.

    ``load_x_m`` is where the roof load acts and ``beam_cog_x_m`` where the top beam's
    weight acts, both measured from the tail end like L1…L8. Half the cylinders sit in
    the front row (hinge L1 or L5), half in the rear row (L3 or L7). Moments about the
    rear hinge give the front row; vertical balance gives the rear row.
    """
    c = _per_support(params, support)
    q_roof, _ = loads(params, support, floor_pressure_pa)
    q_roof = np.asarray(q_roof)
    x_q = as_finite("load_x_m", load_x_m)
    x_g = as_finite("beam_cog_x_m", beam_cog_x_m)
    span = c["x_front"] - c["x_rear"]
    if np.any(span <= 0):
        raise ValueError("front and rear cylinder hinges coincide (L1 = L3 or L5 = L7)")
    per_row = params.n_cylinders / 2
    front_vertical = (q_roof * (x_q - c["x_rear"]) + c["G_beam"] * (x_g - c["x_rear"])) / span
    rear_vertical = q_roof + c["G_beam"] - front_vertical
    front = front_vertical / (per_row * c["sin_front"])
    rear = rear_vertical / (per_row * c["sin_rear"])
    return _scalar_or_array(front), _scalar_or_array(rear)


def breakaway_force(
    params: TsrParams, support: ArrayLike, floor_pressure_pa: ArrayLike
) -> np.ndarray | float:
    """Largest static friction fs·(Q_roof + Q_floor) in N: the force that starts a support."""
    q_roof, q_floor = loads(params, support, floor_pressure_pa)
    return _scalar_or_array(params.fs * (np.asarray(q_roof) + np.asarray(q_floor)))


def drive_force(
    params: TsrParams,
    support: ArrayLike,
    floor_pressure_pa: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    stribeck: bool = True,
) -> np.ndarray | float:
    """Moving-cylinder force in N to drive a support at speed ``v`` and acceleration ``a``.

    T = f(v)·(Q_roof + Q_floor) + m·a (Eq. 8–11); f is Stribeck, or fd when
    ``stribeck`` is False (the paper's "traditional simplified model").
    """
    c = _per_support(params, support)
    q_roof, q_floor = loads(params, support, floor_pressure_pa)
    v = as_finite("v", v)
    a = as_finite("a", a)
    f = (
        stribeck_coefficient(params, v)
        if stribeck
        else np.broadcast_to(np.asarray(params.fd), np.shape(v)).astype(float)
    )
    return _scalar_or_array(f * (np.asarray(q_roof) + np.asarray(q_floor)) + c["m"] * a)


def stribeck_coefficient(params: TsrParams, v: ArrayLike) -> np.ndarray:
    """The Stribeck coefficient of ``params`` at speed ``v`` (array)."""
    v = np.asarray(v, dtype=float)
    return params.fd + (params.fs - params.fd) * np.exp(-((v / params.v_st) ** 2))


@dataclass(frozen=True)
class PressureWindow:
    """Open window for the moving support's base pressure, in Pa.

    ``low`` < P < ``high`` is Eq. 14: above ``low`` the roof still gets p_min, below
    ``high`` the stationary support holds at the worst case f = fs, ẍ = a_max.
    The floor caps every contact pressure at ``p_max_pa``, so the usable window is
    ``low`` < P <= ``upper``. ``feasible`` is False where that window is empty.
    Unpacks as ``low, high = pressure_window(...)``.
    """

    low: np.ndarray | float
    high: np.ndarray | float
    p_max_pa: np.ndarray | float

    def __iter__(self) -> Iterator[np.ndarray | float]:
        return iter((self.low, self.high))

    @property
    def upper(self) -> np.ndarray | float:
        """The usable upper end: min(high, p_max)."""
        return _scalar_or_array(np.minimum(self.high, self.p_max_pa))

    @property
    def feasible(self) -> np.ndarray | bool:
        """True where some base pressure satisfies roof, holding and floor limits."""
        ok = np.asarray(self.low) < np.asarray(self.upper)
        return bool(ok) if ok.ndim == 0 else ok

    def contains(self, pressure_pa: ArrayLike) -> np.ndarray | bool:
        """True where ``pressure_pa`` lies inside the usable window."""
        p = np.asarray(pressure_pa, dtype=float)
        ok = (np.asarray(self.low) < p) & (p < np.asarray(self.high)) & (p <= self.p_max_pa)
        return bool(ok) if ok.ndim == 0 else ok


def pressure_window(
    params: TsrParams,
    moving_support: ArrayLike,
    stationary_pressure_pa: ArrayLike,
    p_min_pa: ArrayLike,
    p_max_pa: ArrayLike,
    a_max: ArrayLike,
) -> PressureWindow:
    """Base-pressure window of the moving support (Eq. 14), with the floor limit p_max.

    The stationary support is set at ``stationary_pressure_pa``; ``a_max`` is the
    largest drive acceleration in m/s².
    """
    moving = check_support(moving_support)
    p_stat = check_non_negative("stationary_pressure_pa", stationary_pressure_pa)
    p_min = check_non_negative("p_min_pa", p_min_pa)
    p_max = check_positive("p_max_pa", p_max_pa)
    a_max = check_non_negative("a_max", a_max)
    mov = _per_support(params, moving)
    sta = _per_support(params, 3 - moving)
    low = (p_min * mov["S_roof"] + mov["G"]) / mov["S_floor"]
    high = (
        p_stat * sta["S_floor"] - mov["m"] * a_max / (2 * params.fs) - (sta["G"] - mov["G"]) / 2
    ) / mov["S_floor"]
    low, high, p_max = np.broadcast_arrays(low, high, p_max)
    return PressureWindow(_scalar_or_array(low), _scalar_or_array(high), _scalar_or_array(p_max))


def drive_margin(
    params: TsrParams,
    moving_support: int,
    moving_pressure_pa: float,
    p_min_pa: float,
    force_n: float,
    force_limit_n: float,
    friction_margin: float,
) -> float:
    """A drive's safety margin: the least of its three shares of capacity left, each
    ``1 - demand / capacity`` (0 where it fails, clipped at 0).

    - roof: the moving beam's roof pressure (Eq. 1-7 at ``moving_pressure_pa``) above the
      roof criterion, ``1 - p_min / P_roof``; it grows with the setting pressure;
    - cylinder: ``1 - force / limit``, the room left before the relief valve;
    - stationary part: ``1 - force / holding``, from ``friction_margin`` (holding over
      force, minus one).

    The last two shrink with the setting pressure (the drive force T = f·(Q_roof + Q_floor)
    + m·a grows with it), so where p_min > 0 the margin peaks inside the window.
    """
    roof_pa = float(roof_pressure(params, moving_support, moving_pressure_pa))
    roof = 1.0 - p_min_pa / roof_pa if roof_pa > 0 else 0.0
    cylinder = 1.0 - force_n / force_limit_n
    stationary = 1.0 - 1.0 / (1.0 + friction_margin) if friction_margin > -1.0 else 0.0
    return max(0.0, min(roof, cylinder, stationary))

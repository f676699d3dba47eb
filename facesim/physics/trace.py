"""Per-step arrays of one face command, and the preallocated buffer that records them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from facesim.physics.parts import FrictionPart


@dataclass(frozen=True, eq=False)
class FaceTrace:
    """Per-step arrays of one command; row k is the state after step k (SI units).

    ``xy_m``/``v_m_s`` are (steps, bodies, 2) for ``MoveResult.bodies``; cylinder forces
    are per driven cylinder; margins (fs·N − holding force) and base setting
    pressures per set part; pan angles and the S-bend offset (pan x minus conveyor
    line) per pan in the command. An advance has one cylinder, its stationary part's
    margin and both parts' pressures (support 1, support 2).
    """

    t_s: np.ndarray
    xy_m: np.ndarray
    v_m_s: np.ndarray
    cylinder_force_n: np.ndarray
    friction_margin_n: np.ndarray
    setting_pressure_pa: np.ndarray
    pan_angle_rad: np.ndarray
    sbend_offset_m: np.ndarray


class FaceRecorder:
    """Preallocated per-step arrays of one face command."""

    def __init__(self, n: int, n_bodies: int, n_cyl: int, n_held: int, n_pans: int) -> None:
        self.xy = np.zeros((n, n_bodies, 2))
        self.v = np.zeros((n, n_bodies, 2))
        self.force = np.zeros((n, n_cyl))
        self.margin = np.zeros((n, n_held))
        self.pressure = np.zeros((n, n_held))
        self.angle = np.zeros((n, n_pans))
        self.offset = np.zeros((n, n_pans))

    def write(
        self,
        k: int,
        bodies: list[pymunk.Body],
        cylinders: list[pymunk.PinJoint],
        held: list[FrictionPart],
        limits: list[float],
        pressures: list[float],
        pans: list[pymunk.Body],
        inv_dt: float,
        conveyor_x_m: float,
    ) -> None:
        """Write row ``k``: the state after step ``k``."""
        self.xy[k] = [tuple(b.position) for b in bodies]
        self.v[k] = [tuple(b.velocity) for b in bodies]
        self.force[k] = [c.impulse * inv_dt for c in cylinders]
        self.margin[k] = [
            lim - p.pivot.impulse * inv_dt for p, lim in zip(held, limits, strict=True)
        ]
        self.pressure[k] = pressures
        self.angle[k] = [p.angle for p in pans]
        self.offset[k] = [p.position.x - conveyor_x_m for p in pans]

    def freeze(self, steps: int, dt: float) -> FaceTrace:
        """The first ``steps`` rows as a trace, timed every ``dt`` s."""
        return FaceTrace(
            t_s=dt * np.arange(1, steps + 1),
            xy_m=self.xy[:steps],
            v_m_s=self.v[:steps],
            cylinder_force_n=self.force[:steps],
            friction_margin_n=self.margin[:steps],
            setting_pressure_pa=self.pressure[:steps],
            pan_angle_rad=self.angle[:steps],
            sbend_offset_m=self.offset[:steps],
        )

"""The face world in plan view: every TSR, the conveyor, the cutter, platforms, end supports.

Only the bodies a command moves, and the parts that react to it, are put into the
pymunk space for that command; everything else is set and out of the space, so an
idle face costs nothing and a step costs the same on a 15 m and a 200 m face.

- TSRs are :class:`TsrRig` s (two friction parts and their moving cylinders).
- The conveyor (pans, push cylinders, pushes) is :mod:`facesim.physics.conveyor`.
- Pulling cylinders join each TSR's support 2 to its section's platform, a friction
  part on the floor that may yaw, so the two parallel cylinders share its pull equally
  (with the yaw locked the split is statically indeterminate and pymunk loads one
  cylinder more than the other).
- A set part has slipped when its friction saturated and it slid more than 1 mm
  during a command (:mod:`facesim.physics.stepping`): the iterative solver lets a part
  that holds well within its friction creep by solver residuals, which is not a slip.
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
from facesim.physics.conveyor import ConveyorPushes
from facesim.physics.parts import FrictionPart, cold, make_cylinder, pin_length
from facesim.physics.stepping import Move, step_move
from facesim.physics.trace import FaceTrace
from facesim.physics.tsr import SOLVER_ITERATIONS, DriveMemo, TsrRig
from facesim.scenario.layout import FaceLayout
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


class FaceWorld(ConveyorPushes):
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
        memo = DriveMemo()
        x1, x2 = layout.support_1_x_m, layout.support_2_x_m
        self.rigs = [
            TsrRig(robots.tsr, f"tsr{j}", y, x1, x2, self.p_max_pa, memo)
            for j, y in enumerate(layout.tsr_y_m.tolist())
        ]
        self._build_conveyor()
        g = robots.tsr.model.g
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

    # -- state, read as arrays ----------------------------------------------------------

    def tsr_x_m(self) -> np.ndarray:
        """(n_tsrs, 2) x of support 1 and support 2 of every TSR."""
        return np.array(
            [(r.support_1.body.position.x, r.support_2.body.position.x) for r in self.rigs]
        )

    def set_tsr_x_m(self, advance_m: list[list[float]]) -> None:
        """Set every TSR's parts at rest at their advances ``[tsr][support - 1]`` in m
        (the face state's), on their lines along the face."""
        for j, advances in enumerate(advance_m):
            self.place_tsr(j, advances)

    def place_tsr(self, tsr: int, advances: list[float]) -> None:
        """Set TSR ``tsr``'s parts at rest at ``advances[support - 1]`` in m, on its line."""
        lay = self.layout
        y = float(lay.tsr_y_m[tsr])
        for part, x, advance in zip(
            self.rigs[tsr].bodies, (lay.support_1_x_m, lay.support_2_x_m), advances, strict=True
        ):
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
        fraction = cmd.speed_fraction
        # The pump's share stretches the §4.4 trapezoid in time (None: the rated one).
        slower = drive_profile(cmd.stroke_m, drive.duration_s / fraction, drive.ramp_s / fraction)
        res = rig.drive(
            self.space,
            self.dt_s,
            cmd.support,
            cmd.stroke_m,
            pressure,
            profile=slower if fraction != 1.0 else None,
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
            cold(rig.cylinder)
            rig.cylinder.max_force = tsr.thrust_limit_n / tsr.area_ratio
            rig.cylinder.distance = pin_length(rig.cylinder)
            rams.append(rig.cylinder)
        platform.drive(space)
        platform.body.angular_velocity = 0.0
        for j in lay.tsrs_of_section(cmd.section):
            cold(self.pull_rams[j])
        pulls = [self.pull_rams[j] for j in lay.tsrs_of_section(cmd.section)]
        rated_s = plat_params.pull_duration_s
        duration = rated_s / cmd.speed_fraction
        ramp = min(tsr.drive.ramp_s, rated_s / 2) / cmd.speed_fraction
        profile = drive_profile(cmd.stroke_m, duration, ramp)
        x = profile(self.dt_s * np.arange(1, math.ceil(duration / self.dt_s - 1e-9) + 1))[0]
        driven = []
        for pin in pulls:
            pin.max_force = tsr.thrust_limit_n / tsr.area_ratio
            driven.append((pin, (pin_length(pin) - x).tolist()))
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
        """Step the space along the driven cylinders' targets (:func:`step_move`)."""
        pressures = [self._setting_pressure_pa(part) for part in held]
        move = Move(driven, cylinders, moving_parts, held, bodies, names, pans, pressures)
        return step_move(
            self.space,
            self.dt_s,
            move,
            record,
            record_every,
            substeps,
            group_margin,
            accurate_above_n,
            self.layout.conveyor_x_m,
        )

    def _setting_pressure_pa(self, part: FrictionPart) -> float:
        """Base setting pressure of a TSR part; a platform's (weight over its plan area)."""
        for rig in self.rigs:
            if part is rig.support_1:
                return rig.pressure_pa[0]
            if part is rig.support_2:
                return rig.pressure_pa[1]
        return part.normal_n / (self.layout.platform_length_m * self.layout.section_width_m)

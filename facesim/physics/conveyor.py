"""The conveyor of the face world: pans, push cylinders, and pushes that lay the S-bend.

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
  most the pans' friction (``derived.conveyor_push_n``), an assumption standing in for
  a guide's clearance: rigid guides on two TSRs fix two points of the pans 2 m apart
  along the face, which pans that a neighbour's bend has turned cannot span, so they
  pulled both supports aside until they slipped (78 kN pushes, 8.8x the closed form,
  in 3 of 36 shifts). Where a neighbour's bend has already laid the pushed pans past
  the new line, their cylinders hold them and that side lays no bend.
- pymunk's RotaryLimitJoint acts only once a joint is past its limit, and an
  iterative solver lets it yield under load, so the solver limit sits at
  ``_LIMIT_INSET`` of the articulation limit, and once a push cylinder carries more
  than ``_ACCURATE_LOAD`` times its pans' friction (it is pushing the chain against
  its limits, towards a stall) the rest of that push is solved in finer sub-steps
  with more solver iterations (:meth:`FaceWorld._step`). Measured over 504 pushes
  against neighbours locked 1–8 TSRs away (or none) on 15–200 m faces, every
  stall came at the cylinder limit and no joint passed 0.971 of the articulation
  limit; in 8 h shifts (every strategy) the joints stay within 0.88 of it. Pans keep
  their real yaw inertia: scaled up, the bend's cylinders fight each other through the
  stiffened pans. The constraints are added from the pushed pans outwards, so one
  Gauss-Seidel sweep carries the push along the chain.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pymunk

from facesim.errors import UserInputError
from facesim.model import drive_profile
from facesim.physics.commands import MoveResult, PushConveyor
from facesim.physics.parts import FrictionPart, cold, make_cylinder, pin_length
from facesim.physics.tsr import SOLVER_ITERATIONS, TsrRig
from facesim.scenario import derived
from facesim.scenario.layout import FaceLayout, sbend_joint_drops_m
from facesim.scenario.schema import Scenario

_PUSH_RAMP_S = 1.0  # assumed: push cylinders reach their speed in 1 s
_LIMIT_INSET = 0.85  # solver limit / articulation limit; see module doc
_PUSH_SUBSTEPS = 2
_LIMIT_MAX_BIAS_RAD_S = 1e-3  # undo an overshoot gently, not by a force spike at the next push
_PUSH_ITERATIONS = 20
# A push cylinder loaded past 3x its pans' friction (derived.conveyor_push_n) drives
# the chain against its articulation limits; the rest of that push is solved finely.
_ACCURATE_LOAD = 3.0
_BEND_ARTICULATION = 0.8  # assumed: a planned S-bend keeps 20 % of each joint's articulation
_BEND_MIN_PUSH_M = 1e-3  # a bend cylinder whose pan is this close to its plan floats


class ConveyorPushes:
    """The conveyor part of :class:`facesim.physics.face.FaceWorld`, which mixes it in.

    The face world provides the layout, the space, the TSR rigs and the stepping loop.
    """

    layout: FaceLayout
    scenario: Scenario
    space: pymunk.Space
    dt_s: float
    rigs: list[TsrRig]
    _tsr: Callable[[int], TsrRig]
    _step: Callable[..., MoveResult]

    def _build_conveyor(self) -> None:
        """Build the pans, their joints and floor friction, and the push cylinders."""
        layout, scenario = self.layout, self.scenario
        robots = scenario.robots
        g = robots.tsr.model.g
        conv = robots.conveyor
        half = layout.pan_length_m / 2
        self.alpha_rad = math.radians(conv.max_articulation_deg)
        solver_limit = _LIMIT_INSET * self.alpha_rad
        self.pans: list[pymunk.Body] = []
        self.pan_friction: list[tuple[pymunk.PivotJoint, pymunk.GearJoint]] = []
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
        self.push_closed_m = [pin_length(ram) for ram in self.push_rams]
        # The relay bar runs in a guide on support 1: the pushed pans keep to their TSRs
        # along the face, so a bend's draw cannot make the chain creep along it. The
        # guide holds with at most the pans' friction (see the module doc).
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
        self._window = layout.sbend_min_pans + 2
        self._accurate_push_n = _ACCURATE_LOAD * derived.conveyor_push_n(scenario)

    def _index_push_cylinders(self) -> None:
        """The pan each push cylinder pushes; the TSR of each TSR's cylinder."""
        self._ram_tsr = {ram: j for j, ram in enumerate(self.push_rams)}
        self._ram_pan = {ram: int(self.layout.tsr_pan[j]) for ram, j in self._ram_tsr.items()}
        self._ram_pan |= {ram: self.pans.index(ram.b) for ram in self.end_rams}

    def _cold_push(self, window: range) -> None:
        """Start a push's cylinders, guides and the window's pan constraints cold."""
        for constraint in (*self.push_rams, *self.push_guides, *self.end_rams):
            cold(constraint)
        for i in window:
            for constraint in self.pan_friction[i]:
                cold(constraint)
        for i in range(window.start, window.stop - 1):
            for constraint in self.pan_joints[i]:
                cold(constraint)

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
            pin_length(ram) - closed
            for ram, closed in zip(self.push_rams, self.push_closed_m, strict=True)
        ]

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
        duration = stroke / (conv.push_speed_m_per_s * cmd.speed_fraction)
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
            start = ram.distance = pin_length(ram)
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
        them and the rest of it turns as one lever. Where a neighbour's bend has laid the
        pushed pans ahead of the new line already, that side has no bend to lay.
        """
        lay = self.layout
        length, half = lay.pan_length_m, lay.pan_length_m / 2
        cap = _BEND_ARTICULATION * self.alpha_rad
        goals: dict[pymunk.PinJoint, float] = {}
        for first, edge, sign in (
            (pushed_pans[0], window.start, -1.0),
            (pushed_pans[-1], window.stop - 1, 1.0),
        ):
            held = [
                ram.b.local_to_world(ram.anchor_b).x - lay.conveyor_x_m
                for ram in pushed
                if self._ram_pan[ram] == first
            ]
            if min(held) >= line_m - _BEND_MIN_PUSH_M:
                continue  # a neighbour's bend laid the pushed pans ahead: no bend to lay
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


def _ram_length_to_m(ram: pymunk.PinJoint, x_m: float) -> float:
    """Push-cylinder length that puts its pan's anchor on the line ``x_m`` (plan x)."""
    support = ram.a.local_to_world(ram.anchor_a)
    anchor = ram.b.local_to_world(ram.anchor_b)
    return math.hypot(x_m - support.x, anchor.y - support.y)

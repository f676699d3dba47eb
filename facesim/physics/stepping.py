"""The stepping loop of a face move (a conveyor push, a platform pull): Chipmunk steps
along the driven cylinders' targets, watching for stalls and slips.

The loop does per step only what the next step depends on: the cylinders' targets
(planned for the whole move at once), the friction of the moving parts and of the set
parts near their limit, the peak force (a push past its accurate load is solved finely
from the next step on) and the stall test. What the result reports over the whole move
(the set parts' largest holding forces, the pan joints' articulation, the peak total
force) is taken from the per-step readings afterwards, with the same float operations
in the same order, so it is the same to the bit. The readings are kept in flat arrays
of C doubles (``array``, :class:`facesim.physics.chipmunk.SpaceYaws`), not a Python
list a step: lists kept by the thousand set off the garbage collector, whose
collections walk the whole run's heap.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass
from itertools import repeat
from operator import mul

import numpy as np
import pymunk

from facesim.physics import chipmunk as cp
from facesim.physics.commands import MoveResult
from facesim.physics.parts import FrictionPart, pin_length
from facesim.physics.trace import FaceRecorder

_STALL_FORCE_FRACTION = 0.999
# A set part loaded to this share of its friction may start to slide: its friction
# limit follows its speed from the next step; below it, it sticks at static friction.
_NEAR_SLIP_FRACTION = 0.9
_STALL_LAG_M = 1e-3  # a cylinder at its limit force this far behind its stroke has stalled
_SLIP_DISTANCE_M = 1e-3  # a set part that slides more than 1 mm has slipped
# A push the conveyor solves accurately (ConveyorPushes) is stepped this finely.
_ACCURATE_ITERATIONS = 200
_ACCURATE_SUBSTEPS = 8


@dataclass(frozen=True, eq=False)
class Move:
    """What a stepped move drives and watches.

    Attributes:
        driven: each driven cylinder and its length in m at the end of every step.
        cylinders: the cylinders whose forces a trace records.
        moving_parts: parts driven along +x, with kinetic friction against the motion.
        held: set parts, each held by its friction pivot.
        bodies: the bodies whose positions the result reports, named by ``names``.
        pans: pans whose joints' articulation is watched (in chain order).
        setting_pressure_pa: base setting pressure of each of ``held``, for a trace.
    """

    driven: list[tuple[pymunk.PinJoint, list[float]]]
    cylinders: list[pymunk.PinJoint]
    moving_parts: list[FrictionPart]
    held: list[FrictionPart]
    bodies: list[pymunk.Body]
    names: list[str]
    pans: list[pymunk.Body]
    setting_pressure_pa: list[float]


def _substep_lengths(
    start_m: np.ndarray, targets_m: np.ndarray, first: int, substeps: int
) -> list[float]:
    """From step ``first`` on, each step's ``substeps`` rows of cylinder lengths, one
    flat list: linear shares of the step's change, ``previous + (target - previous) *
    (s + 1) / substeps`` (one list, not a list per row, for the garbage collector)."""
    previous = np.vstack([start_m[None, :], targets_m[:-1]])[first:]
    change = targets_m[first:] - previous
    shares = np.array([(s + 1) / substeps for s in range(substeps)])
    return (previous[:, None, :] + change[:, None, :] * shares[None, :, None]).ravel().tolist()


def step_move(
    space: pymunk.Space,
    dt_s: float,
    move: Move,
    record: bool,
    record_every: int = 1,
    substeps: int = 1,
    group_margin: bool = False,
    accurate_above_n: float = math.inf,
    conveyor_x_m: float = 0.0,
) -> MoveResult:
    """Step ``space`` along ``move``'s driven cylinders' targets; watch for stalls and slips.

    Each step of ``dt_s`` is ``substeps`` space steps along a linear share of the
    step's target change. ``group_margin`` counts the set parts' friction together.
    From the step a driven cylinder's force passes ``accurate_above_n`` on, the space
    is solved in ``_ACCURATE_SUBSTEPS`` of ``_ACCURATE_ITERATIONS`` each. With
    ``record``, the result's trace keeps every ``record_every``-th step (pan offsets
    from ``conveyor_x_m``).
    """
    held, moving, pans = move.held, move.moving_parts, move.pans
    pins = [pin for pin, _ in move.driven]
    n = len(move.driven[0][1]) if move.driven else 0
    targets = np.array([t for _, t in move.driven]).T.reshape(n, len(pins))
    start = np.array([pin.distance for pin in pins])
    dt = dt_s / substeps
    inv_dt = 1.0 / dt
    lengths = _substep_lengths(start, targets, 0, substeps)
    first = 0  # the step that lengths starts at
    n_driven = len(pins)
    c_space = cp.space_of(space)
    step, set_distance, impulse = cp.space_step, cp.set_pin_distance, cp.impulse
    per_step = repeat(inv_dt)  # impulse x per_step = force in N
    c_driven = [cp.constraint_of(pin) for pin in pins]
    stall_n = [_STALL_FORCE_FRACTION * pin.max_force for pin in pins]
    first_stall_n = min(stall_n, default=math.inf)
    c_pivots = [cp.constraint_of(part.pivot) for part in held]
    yaws = cp.SpaceYaws(space, pans) if pans else None
    limits = [part.breakaway_n for part in held]
    starts = [part.body.position for part in held]
    # A set part loaded near its friction limit on a step has its limit follow its
    # speed on the next (update_pivot); the others stick at static friction.
    near_slip_n = [_NEAR_SLIP_FRACTION * part.pivot_force_n for part in held]
    first_near_slip_n = min(near_slip_n, default=math.inf)
    readings = _Readings([_STALL_FORCE_FRACTION * part.pivot_force_n for part in held])
    add_holding, add_forces = readings.holding.extend, readings.forces.extend
    loaded: list[int] = []  # held at rest (hold()), at static friction
    along = [0.0] * len(moving)  # the moving parts start at rest
    peak = 0.0
    stalled = False
    rec = (
        FaceRecorder(n // record_every, len(move.bodies), len(move.cylinders), len(held), len(pans))
        if record
        else None
    )
    steps = n
    for k in range(n):
        if loaded:
            readings.relimit(k, {i: held[i].update_pivot() for i in loaded})
            for i in loaded:
                near_slip_n[i] = _NEAR_SLIP_FRACTION * held[i].pivot_force_n
            first_near_slip_n = min(near_slip_n)
        at = (k - first) * substeps * n_driven
        for row in range(at, at + substeps * n_driven, n_driven):
            any(map(set_distance, c_driven, lengths[row : row + n_driven]))  # a C call each
            for i, part in enumerate(moving):
                part.apply_friction(1.0, 0.0, along[i])
            step(c_space, dt)
            for i, part in enumerate(moving):
                along[i] = part.keep_on_drive(1.0, 0.0)
        holding = list(map(mul, map(impulse, c_pivots), per_step))  # on the last sub-step
        add_holding(holding)
        if holding and max(holding) >= first_near_slip_n:
            loaded = [i for i, force in enumerate(holding) if force >= near_slip_n[i]]
        else:
            loaded = []
        forces = list(map(mul, map(impulse, c_driven), per_step))
        add_forces(forces)
        if yaws is not None:
            yaws.read()
        if forces:
            peak = max(peak, *forces)
            if peak >= first_stall_n:
                for pin, force, stall in zip(pins, forces, stall_n, strict=True):
                    if force >= stall:
                        stalled |= abs(pin_length(pin) - pin.distance) > _STALL_LAG_M
        if peak > accurate_above_n and substeps < _ACCURATE_SUBSTEPS:
            space.iterations = _ACCURATE_ITERATIONS
            substeps = _ACCURATE_SUBSTEPS
            dt = dt_s / substeps
            inv_dt = 1.0 / dt
            per_step = repeat(inv_dt)
            first = k + 1
            lengths = _substep_lengths(start, targets, first, substeps)
        if rec is not None and (k + 1) % record_every == 0:
            rec.write(
                (k + 1) // record_every - 1,
                move.bodies,
                move.cylinders,
                held,
                limits,
                move.setting_pressure_pa,
                pans,
                inv_dt,
                conveyor_x_m,
            )
        if stalled:
            steps = k + 1
            break
    for body in move.bodies:  # pymunk moves positions at the start of the next step
        body.position = body.position + body.velocity * dt
    resisted, saturated = readings.resisted_n()
    peak_total = readings.peak_total_n(n_driven)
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
        duration_s=steps * dt_s,
        peak_cylinder_force_n=peak,
        peak_total_force_n=peak_total,
        min_friction_margin_n=margin_n,
        friction_margin=margin,
        stalled=stalled,
        slipped=bool(slipped),
        slipped_parts=slipped,
        bodies=tuple(move.names),
        final_xy_m=np.array([tuple(b.position) for b in move.bodies]),
        trace=None if rec is None else rec.freeze(steps // record_every, dt_s * record_every),
        peak_articulation_rad=0.0 if yaws is None else _articulation_rad(yaws.rows()),
    )


class _Readings:
    """The per-step readings of a move whose maxima the result reports: the set parts'
    holding forces and the driven cylinders' forces, each a row per step. Each maximum
    is the one a running comparison step by step would keep ("a larger value replaces
    the kept one", from 0), to the bit.

    Args:
        saturating_n: per set part, the holding force that saturates its friction.
    """

    def __init__(self, saturating_n: list[float]) -> None:
        self.holding = array("d")  # flat: a row of set parts per step
        self.forces = array("d")  # flat: a row of driven cylinders per step
        self._saturating = [saturating_n]  # the limits from step _from[i] on
        self._from = [0]

    def relimit(self, step: int, limits_n: dict[int, float]) -> None:
        """From ``step`` on, set part i's friction limit is ``limits_n[i]``."""
        saturating = self._saturating[-1][:]
        for i, limit in limits_n.items():
            saturating[i] = _STALL_FORCE_FRACTION * limit
        self._saturating.append(saturating)
        self._from.append(step)

    def resisted_n(self) -> tuple[list[float], list[bool]]:
        """Per set part, its largest holding force, and whether a step that raised it
        raised it to the force that saturates its friction."""
        n_held = len(self._saturating[0])
        if not self.holding or not n_held:
            return [0.0] * n_held, [False] * n_held
        holding = np.frombuffer(self.holding).reshape(-1, n_held)
        kept = np.fmax.accumulate(np.vstack([np.zeros((1, n_held)), holding]), axis=0)
        raised = holding > kept[:-1]
        limits = np.array(self._saturating)[
            np.searchsorted(self._from, np.arange(len(holding)), side="right") - 1
        ]
        saturated = (raised & (holding >= limits)).any(axis=0)
        return kept[-1].tolist(), saturated.tolist()

    def peak_total_n(self, n_driven: int) -> float:
        """The largest sum of the ``n_driven`` cylinders' forces on a step (summed in
        order)."""
        if not self.forces:
            return 0.0
        forces = np.frombuffer(self.forces).reshape(-1, n_driven)
        totals = np.add.accumulate(forces, axis=1)[:, -1]
        totals = totals[~np.isnan(totals)]
        return max(0.0, float(totals.max())) if totals.size else 0.0


def _articulation_rad(yaws: np.ndarray) -> float:
    """The largest articulation of a pan joint (a pan's yaw minus its neighbour's, in
    absolute value) on any step, from (steps, pans) yaws in chain order."""
    if yaws.shape[0] == 0 or yaws.shape[1] < 2:
        return 0.0
    return max(0.0, float(np.abs(np.diff(yaws, axis=1)).max()))

"""Chipmunk's C calls for the per-step loops of a move.

pymunk wraps every body and constraint property in Python: an access costs 1.5-5 µs
(a typing mixin's ``__setattr__``, a property, a new ``Vec2d``), while Chipmunk solves
one step of a drive in about 3 µs. The per-step loops of a move (``TsrRig.drive``,
``FaceWorld._step`` and the friction parts they call) therefore call the C library
that pymunk ships directly, through pymunk's own cffi handle and the C pointers its
objects hold; building, adding and removing bodies and constraints, and everything
outside those loops, goes through pymunk's API. pymunk's ``Space.step`` adds only
checks that hold here (no callbacks, no shapes, nothing added or removed while
stepping). Written against pymunk 7 (pyproject pins it below 8).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import ffi, lib
from pymunk.batch import BodyFields

space_step = lib.cpSpaceStep
set_pin_distance = lib.cpPinJointSetDist
impulse = lib.cpConstraintGetImpulse
set_max_force = lib.cpConstraintSetMaxForce
velocity = lib.cpBodyGetVelocity
set_velocity = lib.cpBodySetVelocity
set_force = lib.cpBodySetForce
position = lib.cpBodyGetPosition
angle = lib.cpBodyGetAngle
_GET_BODIES = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_BODY_ID, _ANGLE = BodyFields.BODY_ID.value, BodyFields.ANGLE.value


def _init_pin(c: Any) -> None:
    joint = ffi.cast("cpPinJoint *", c)
    anchors = lib.cpPinJointGetAnchorA(c), lib.cpPinJointGetAnchorB(c)
    distance = lib.cpPinJointGetDist(c)
    lib.cpPinJointInit(joint, lib.cpConstraintGetBodyA(c), lib.cpConstraintGetBodyB(c), *anchors)
    lib.cpPinJointSetDist(c, distance)


def _init_pivot(c: Any) -> None:
    joint = ffi.cast("cpPivotJoint *", c)
    anchors = lib.cpPivotJointGetAnchorA(c), lib.cpPivotJointGetAnchorB(c)
    lib.cpPivotJointInit(joint, lib.cpConstraintGetBodyA(c), lib.cpConstraintGetBodyB(c), *anchors)


def _init_groove(c: Any) -> None:
    joint = ffi.cast("cpGrooveJoint *", c)
    groove = lib.cpGrooveJointGetGrooveA(c), lib.cpGrooveJointGetGrooveB(c)
    anchor = lib.cpGrooveJointGetAnchorB(c)
    a, b = lib.cpConstraintGetBodyA(c), lib.cpConstraintGetBodyB(c)
    lib.cpGrooveJointInit(joint, a, b, *groove, anchor)


def _init_gear(c: Any) -> None:
    joint = ffi.cast("cpGearJoint *", c)
    gearing = lib.cpGearJointGetPhase(c), lib.cpGearJointGetRatio(c)
    lib.cpGearJointInit(joint, lib.cpConstraintGetBodyA(c), lib.cpConstraintGetBodyB(c), *gearing)


def _init_rotary_limit(c: Any) -> None:
    joint = ffi.cast("cpRotaryLimitJoint *", c)
    limits = lib.cpRotaryLimitJointGetMin(c), lib.cpRotaryLimitJointGetMax(c)
    lib.cpRotaryLimitJointInit(
        joint, lib.cpConstraintGetBodyA(c), lib.cpConstraintGetBodyB(c), *limits
    )


_INIT = {
    pymunk.PinJoint: _init_pin,
    pymunk.PivotJoint: _init_pivot,
    pymunk.GrooveJoint: _init_groove,
    pymunk.GearJoint: _init_gear,
    pymunk.RotaryLimitJoint: _init_rotary_limit,
}


def start_cold(constraint: pymunk.Constraint) -> None:
    """Clear the impulse ``constraint`` accumulated in its last steps, in place.

    Chipmunk's own ``cp*Init`` re-initialises the C constraint on the same bodies
    with the same anchors (or gearing, limits, groove), which zeroes its accumulated
    impulse; its distance, force and bias limits are then set back. The constraint
    is then as a fresh copy of it would be (``copy.copy``, a new C constraint made
    by the same ``cp*Init``) without pymunk building one. It must be out of any
    space.
    """
    c = constraint._constraint
    if lib.cpConstraintGetSpace(c) != ffi.NULL:
        raise ValueError("a constraint in a space cannot be started cold")
    limits = (
        lib.cpConstraintGetMaxForce(c),
        lib.cpConstraintGetErrorBias(c),
        lib.cpConstraintGetMaxBias(c),
        lib.cpConstraintGetCollideBodies(c),
    )
    _INIT[type(constraint)](c)
    lib.cpConstraintSetMaxForce(c, limits[0])
    lib.cpConstraintSetErrorBias(c, limits[1])
    lib.cpConstraintSetMaxBias(c, limits[2])
    lib.cpConstraintSetCollideBodies(c, limits[3])


def space_of(space: pymunk.Space) -> Any:
    """The C space behind a pymunk Space."""
    return space._space


def body_of(body: pymunk.Body) -> Any:
    """The C body behind a pymunk Body."""
    return body._body


def constraint_of(constraint: pymunk.Constraint) -> Any:
    """The C constraint behind a pymunk Constraint."""
    return constraint._constraint


class SpaceYaws:
    """The yaws of ``bodies`` on every step of a move, read by one C call a step.

    pymunk's batch iterator (``pymunk.batch``, which it calls experimental: pymunk is
    pinned below 8) appends the angle of every body in the space, in the space's own
    order, to one C array that grows over the move; a body out of the space keeps the
    yaw it had when the move started.
    """

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body]) -> None:
        ids = ffi.gc(lib.pmIntArrayNew(0), lib.pmIntArrayFree)
        self._angles = ffi.gc(lib.pmFloatArrayNew(0), lib.pmFloatArrayFree)
        data = ffi.new("pmBatchedData *")
        data.fields, data.floatArray, data.intArray = _BODY_ID, self._angles, ids
        self._each_body = (space._space, _GET_BODIES, data)
        lib.cpSpaceEachBody(*self._each_body)
        order = memoryview(ffi.buffer(ids.arr, ffi.sizeof("uintptr_t") * ids.num)).cast("P")
        column = {body_id: i for i, body_id in enumerate(order)}
        self._width = len(column)
        self._columns = [column.get(body.id, -1) for body in bodies]
        self._still = [body.angle for body in bodies]  # the yaw of a body out of the space
        self._angles.num = 0
        data.fields = _ANGLE

    def read(self) -> None:
        """Keep every body's yaw as it is now (one row)."""
        lib.cpSpaceEachBody(*self._each_body)

    def rows(self) -> np.ndarray:
        """(rows read, bodies) yaws in rad, a row per :meth:`read`."""
        angles = np.frombuffer(ffi.buffer(self._angles.arr, 8 * self._angles.num))
        every = angles.reshape(-1, self._width)
        out = np.empty((every.shape[0], len(self._columns)))
        for i, (column, still) in enumerate(zip(self._columns, self._still, strict=True)):
            out[:, i] = every[:, column] if column >= 0 else still
        return out

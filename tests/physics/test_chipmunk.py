"""Chipmunk's C calls: a constraint started cold in place, and the batched yaw reads."""

from __future__ import annotations

import copy

import numpy as np
import pymunk
import pytest

from facesim.physics import chipmunk as cp


def _loaded_constraints() -> tuple[pymunk.Space, list[pymunk.Constraint]]:
    """One of each constraint the face world uses, with set limits, after 5 loaded steps."""
    a, b = pymunk.Body(2.0, 3.0), pymunk.Body(1.0, 1.0)
    b.position = (1.3, 0.2)
    ground = pymunk.Body(body_type=pymunk.Body.STATIC)
    constraints = [
        pymunk.PinJoint(a, b, (0.1, 0.0), (0.0, 0.2)),
        pymunk.PivotJoint(ground, b, (0.0, 0.0), (0.0, 0.0)),
        pymunk.GrooveJoint(a, b, (0.0, 0.0), (3.0, 0.0), (0.0, 0.1)),
        pymunk.GearJoint(ground, b, 0.1, 1.0),
        pymunk.RotaryLimitJoint(a, b, -0.1, 0.1),
    ]
    for c in constraints:
        c.max_force, c.error_bias, c.max_bias, c.collide_bodies = 123.0, 0.0, 0.5, False
    constraints[0].distance = 2.5
    space = pymunk.Space()
    space.add(a, b, *constraints)
    a.apply_force_at_local_point((100.0, 30.0))
    for _ in range(5):
        space.step(0.05)
    return space, constraints


def _state(c: pymunk.Constraint) -> tuple:
    kind = type(c)
    return (
        c.impulse,
        *(getattr(c, name) for name in kind._pickle_attrs_init[2:]),
        *(getattr(c, name) for name in kind._pickle_attrs_general),
    )


def test_a_constraint_started_cold_is_a_fresh_copy_of_itself() -> None:
    space, constraints = _loaded_constraints()
    space.remove(*constraints)
    assert sum(c.impulse > 0 for c in constraints) >= 4  # they carried impulse
    copies = [copy.copy(c) for c in constraints]
    for c in constraints:
        cp.start_cold(c)
    assert [_state(c) for c in constraints] == [_state(c) for c in copies]
    assert all(c.impulse == 0.0 for c in constraints)
    assert constraints[0].distance == 2.5 and constraints[0].max_force == 123.0


def test_a_constraint_in_a_space_is_not_started_cold() -> None:
    _, constraints = _loaded_constraints()
    with pytest.raises(ValueError, match="in a space"):
        cp.start_cold(constraints[0])


def test_batched_yaws_are_each_bodys_angle_in_the_order_asked() -> None:
    space = pymunk.Space()
    bodies = [pymunk.Body(1.0, 1.0) for _ in range(6)]
    for i, body in enumerate(bodies):
        body.angle = 1e-3 * (i + 1) ** 1.5
    space.add(*bodies)
    space.remove(bodies[2])  # the space reorders its bodies
    yaws = cp.SpaceYaws(space, bodies[::-1])
    yaws.read()
    bodies[0].angle = 0.25
    yaws.read()
    rows = yaws.rows()
    expected = np.array([b.angle for b in bodies[::-1]])
    assert rows.shape == (2, 6)
    assert rows[1].tolist() == expected.tolist()  # bit for bit; bodies[2] kept its yaw
    assert rows[0, -1] == 1e-3 and rows[1, -1] == 0.25

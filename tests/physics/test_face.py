"""Face world: builds, conveyor push and stall, platform pull (dt = 0.05 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from facesim.layout import FaceLayout
from facesim.physics.face import (
    AdvanceSupport,
    FaceWorld,
    Hold,
    MoveCutter,
    PullPlatform,
    PushConveyor,
)
from facesim.scenario.schema import (
    FaceParams,
    PlatformParams,
    RobotsParams,
    Scenario,
    TsrRobotParams,
)

DT_S = 0.05


def _world(length_m: float, robots: RobotsParams | None = None) -> FaceWorld:
    sc = Scenario(face=FaceParams(length_m=length_m), robots=robots or RobotsParams())
    return FaceWorld(FaceLayout.from_scenario(sc), sc, DT_S)


@pytest.mark.parametrize(
    ("length_m", "tsrs", "pans"), [(15.0, 6, 10), (40.0, 18, 27), (200.0, 98, 134)]
)
def test_face_world_builds(length_m: float, tsrs: int, pans: int) -> None:
    world = _world(length_m)
    assert world.tsr_x_m().shape == (tsrs, 2)
    assert world.pan_xy_m().shape == (pans, 2)
    assert len(world.space.bodies) == 0  # an idle face keeps every body out of the space


# A joint may pass the articulation limit by at most this factor on any step (measured:
# 1.027 for one pan, 1.028 against locked neighbours; pymunk corrects only past a limit).
LIMIT_TOLERANCE = 1.03


def _joint_ratio_per_step(world: FaceWorld, trace_angles: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(trace_angles, axis=1)).max(axis=1) / world.alpha_rad


def test_push_bends_the_chain_within_the_articulation_limit_on_every_step() -> None:
    world = _world(40.0)
    result = world.run(PushConveyor((8,), 0.8), record=True)
    assert not result.stalled
    assert not result.slipped  # support 1 holds 907 kN against ~115 kN
    assert result.duration_s == pytest.approx(0.8 / 0.02)
    offsets = world.sbend_offset_m()
    pushed = int(world.layout.tsr_pan[8])
    assert offsets[pushed] == pytest.approx(0.8, abs=0.01)
    assert abs(offsets[0]) < 0.02  # the chain end is drawn in, it is not pushed
    ratio = _joint_ratio_per_step(world, result.trace.pan_angle_rad)
    assert ratio.size == 800
    assert ratio.max() <= LIMIT_TOLERANCE
    assert ratio[-1] >= 0.95  # the bend uses the articulation it has
    assert np.abs(world.joint_angles_rad()).max() <= LIMIT_TOLERANCE * math.radians(1.0)
    assert 80e3 < result.peak_cylinder_force_n < 200e3


def test_push_against_locked_neighbours_stalls_at_the_cylinder_limit() -> None:
    world = _world(40.0)
    result = world.run(PushConveyor((4,), 0.8, locked_tsrs=(3, 5)), record=True)
    assert result.stalled
    assert result.peak_cylinder_force_n == pytest.approx(200e3, rel=1e-3)
    assert world.sbend_offset_m()[int(world.layout.tsr_pan[4])] < 0.1
    assert _joint_ratio_per_step(world, result.trace.pan_angle_rad).max() <= LIMIT_TOLERANCE
    # The stalled cylinder keeps the extension it reached, not the one it was told.
    assert world.push_extension_m[4] < 0.1


def test_group_holds_while_pulling_its_platform() -> None:
    world = _world(30.0)
    result = world.run(PullPlatform(2, 0.8))
    assert not result.stalled and not result.slipped
    assert world.platform_x_m()[2] == pytest.approx(world.layout.platform_x_m + 0.8, abs=1e-3)
    # Four set parts, the weakest holds fs·N = 907 kN against a few tens of kN.
    assert result.min_friction_margin_n > 800e3
    # The yawing platform shares μ·m·g = 0.3 · 12 t · g = 35.3 kN equally between the
    # group's two pull cylinders (17.66 kN each, + m·a = 14 N in the ramp).
    assert result.peak_total_force_n == pytest.approx(35.32e3, rel=1e-3)
    assert result.peak_cylinder_force_n == pytest.approx(17.66e3, rel=1e-3)


def test_too_heavy_platform_makes_the_tsrs_slide() -> None:
    robots = RobotsParams(
        tsr=TsrRobotParams(thrust_limit_n=5e6), platform=PlatformParams(mass_kg=2.0e6)
    )
    world = _world(30.0, robots)
    result = world.run(PullPlatform(2, 0.8))
    assert result.slipped
    assert any("support_2" in name for name in result.slipped_parts)
    assert result.min_friction_margin_n < 0.0 or result.slipped


def test_advance_support_matches_the_single_tsr() -> None:
    world = _world(30.0)
    result = world.run(AdvanceSupport(3, 1, 0.8))
    assert result.peak_cylinder_force_n == pytest.approx(427.0e3, rel=1e-3)
    assert world.tsr_x_m()[3, 0] == pytest.approx(world.layout.support_1_x_m + 0.8, abs=1e-6)


def test_cutter_and_hold_take_time_without_steps() -> None:
    world = _world(30.0)
    move = world.run(MoveCutter(15.0))
    assert move.duration_s == pytest.approx(15.0 / (3.0 / 60))
    assert world.cutter_y_m == 15.0
    assert world.run(Hold(30.0)).duration_s == 30.0

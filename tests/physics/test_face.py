"""Face world: builds, conveyor push and stall, platform pull (dt = 0.05 s)."""

from __future__ import annotations

import numpy as np
import pytest

from facesim.errors import UserInputError
from facesim.physics.face import (
    AdvanceSupport,
    FaceWorld,
    Hold,
    MoveCutter,
    PullPlatform,
    PushConveyor,
)
from facesim.scenario import derived
from facesim.scenario.layout import FaceLayout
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


def _joint_ratio_per_step(world: FaceWorld, trace_angles: np.ndarray) -> np.ndarray:
    """Largest pan-joint articulation on each recorded step, over the articulation limit."""
    return np.abs(np.diff(trace_angles, axis=1)).max(axis=1) / world.alpha_rad


def test_push_while_its_neighbours_hold_bends_the_chain_within_the_articulation_limit() -> None:
    world = _world(40.0)
    pans = world.layout.tsr_pan
    window = world.push_window((0,))
    holding = max(j for j in range(world.layout.n_tsrs) if pans[j] < window.stop)  # TSR 10
    before = world.sbend_offset_m()
    result = world.run(PushConveyor((0,), 0.8, locked_tsrs=(holding,)), record=True)
    assert not result.stalled
    assert not result.slipped
    assert result.duration_s == pytest.approx(0.8 / 0.02)
    offsets = world.sbend_offset_m()
    assert offsets[pans[0]] == pytest.approx(0.8, abs=0.005)
    assert offsets[0] == pytest.approx(0.8, abs=0.02)  # the end support pushes the end zone
    assert offsets[pans[holding] :] == pytest.approx(before[pans[holding] :], abs=1e-6)
    # One S-bend from the new line down to the holding neighbour, with no kink in it.
    bend = offsets[pans[0] : pans[holding] + 1]
    assert np.all(np.diff(bend) <= 2e-3)
    ratio = _joint_ratio_per_step(world, result.trace.pan_angle_rad)
    assert ratio.size == 800
    assert ratio.max() <= 1.0  # measured 0.850: every step, from the physics
    assert result.peak_articulation_rad == pytest.approx(ratio.max() * world.alpha_rad)
    assert ratio[-1] >= 0.6  # the bend uses the articulation it has
    # Every cylinder in the bend moves its own pans: no lever loads up the pushed one.
    closed_form = derived.conveyor_push_n(world.scenario)
    assert closed_form < result.peak_cylinder_force_n < 2 * closed_form


def test_pushes_across_the_face_keep_the_chain_within_the_limit_and_in_place() -> None:
    world = _world(30.0)
    lay = world.layout
    closed_form = derived.conveyor_push_n(world.scenario)
    for section in range(lay.n_sections):
        result = world.run(PushConveyor(lay.tsrs_of_section(section), 0.8), record=True)
        assert not result.stalled
        assert _joint_ratio_per_step(world, result.trace.pan_angle_rad).max() <= 1.0
        assert result.peak_cylinder_force_n < 2 * closed_form
    # The whole conveyor, end zones included, is on the new line, where it was along the face.
    assert world.sbend_offset_m() == pytest.approx(np.full(lay.n_pans, 0.8), abs=0.02)
    assert world.pan_xy_m()[:, 1] == pytest.approx(lay.pan_y_centre_m, abs=0.01)


def test_push_of_pans_a_neighbours_bend_has_turned_holds_its_supports() -> None:
    # Sections 0 and 1 pushed first lay their bend over sections 2 and 3, so section 3's
    # pans are turned when it is pushed past section 2, still on the old line. Relay-bar
    # guides on both of its TSRs would fix two points of the turned pans along the face
    # 2 m apart, which they cannot span: the guides then pulled both supports 1 aside
    # until they slipped (measured 78.1 kN, 8.8x the closed form, margin 0).
    world = _world(25.0)
    lay = world.layout
    for section in (0, 1):
        world.run(PushConveyor(lay.tsrs_of_section(section), 0.8))
    pan = int(lay.tsr_pan[lay.tsrs_of_section(3)[0]])
    assert abs(world.pan_angles_rad()[pan]) > 0.2 * world.alpha_rad  # the pans are turned
    result = world.run(PushConveyor(lay.tsrs_of_section(3), 0.8), record=True)
    assert not result.slipped
    closed_form = derived.conveyor_push_n(world.scenario)
    assert closed_form < result.peak_cylinder_force_n < 2 * closed_form  # measured 1.14x
    assert result.friction_margin > 5.0  # measured +6975 %: the supports hold far inside fs·N
    assert world.pan_xy_m()[:, 1] == pytest.approx(lay.pan_y_centre_m, abs=0.01)


def test_push_to_a_line_a_neighbours_bend_has_passed_lays_no_bend() -> None:
    # Sections 0 and 1 at 0.8 m lay their bend over section 3's pans (0.70 and 0.61 m);
    # a half push of section 3 to 0.4 m moves nothing. A bend planned down from 0.4 m
    # kinked at the held pans and stalled at the 200 kN relief.
    world = _world(40.0)
    lay = world.layout
    for section in (0, 1):
        world.run(PushConveyor(lay.tsrs_of_section(section), 0.8))
    tsrs = lay.tsrs_of_section(3)
    assert world.push_pan_offsets_m()[list(tsrs)].min() > 0.6
    before = world.sbend_offset_m().copy()
    result = world.run(PushConveyor(tsrs, 0.4, from_offset_m=0.0), record=True)
    assert not result.stalled
    assert result.peak_cylinder_force_n < 2 * derived.conveyor_push_n(world.scenario)
    assert world.sbend_offset_m() == pytest.approx(before, abs=1e-3)  # measured 0.1 mm


def test_bend_cylinders_carry_their_own_pans_friction() -> None:
    world = _world(30.0)
    result = world.run(PushConveyor((4, 5), 0.8), record=True)
    plateau = np.median(result.trace.cylinder_force_n[100:-100], axis=0)
    # The two pushed cylinders come first; the bend's pull adds to them (measured 1.13×).
    closed_form = derived.conveyor_push_n(world.scenario)
    assert plateau[2:].max() == pytest.approx(closed_form, rel=0.03)
    assert plateau[:2].max() < 1.25 * closed_form


def test_push_against_locked_neighbours_stalls_at_the_cylinder_limit() -> None:
    world = _world(40.0)
    result = world.run(PushConveyor((4,), 0.8, locked_tsrs=(3, 5)), record=True)
    assert result.stalled
    assert result.peak_cylinder_force_n == pytest.approx(200e3, rel=1e-3)
    assert world.sbend_offset_m()[int(world.layout.tsr_pan[4])] < 0.01
    assert _joint_ratio_per_step(world, result.trace.pan_angle_rad).max() <= 1.0
    # The stalled cylinder keeps the extension it reached, not the one it was told.
    assert world.push_extension_m[4] < 0.01


def test_push_whose_bend_does_not_fit_between_holding_neighbours_stalls() -> None:
    world = _world(40.0)
    # 9 pans to either holding TSR: too few for a 0.8 m bend within the limit.
    result = world.run(PushConveyor((8,), 0.8, locked_tsrs=(0, 17)), record=True)
    assert result.stalled
    assert result.peak_cylinder_force_n == pytest.approx(200e3, rel=1e-3)
    assert world.sbend_offset_m()[int(world.layout.tsr_pan[8])] < 0.1
    ratio = _joint_ratio_per_step(world, result.trace.pan_angle_rad)
    assert ratio.max() <= 1.0  # measured 0.883
    assert result.peak_articulation_rad == pytest.approx(ratio.max() * world.alpha_rad)


@pytest.mark.parametrize(
    ("command", "field"),
    [
        (PushConveyor((), 0.8), "tsrs"),
        (PushConveyor((99,), 0.8), "tsr"),
        (PushConveyor((4,), 0.0), "stroke_m"),
        (PushConveyor((4,), 1.0), "stroke_m"),  # past the 0.9 m push-cylinder stroke
        (PushConveyor((4, 6), 0.8, locked_tsrs=(5,)), "locked_tsrs"),  # between pushed pans
        (PushConveyor((0,), 0.8, locked_tsrs=(17,)), "locked_tsrs"),  # beyond the S-bend
    ],
)
def test_bad_push_names_its_field(command: PushConveyor, field: str) -> None:
    world = _world(40.0)
    with pytest.raises(UserInputError) as err:
        world.run(command)
    assert err.value.field == field
    assert len(world.space.bodies) == 0  # nothing was put into the space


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


def _drives(world: FaceWorld, tsrs: range) -> list[tuple]:
    """Support 1 then support 2 of each of ``tsrs`` driven by one web: per drive, its
    peak force and margin and where the two parts stopped."""
    out = []
    for j in tsrs:
        for support in (1, 2):
            result = world.run(AdvanceSupport(j, support, 0.8))
            out.append((result.peak_cylinder_force_n, result.min_friction_margin_n))
            out.append(tuple(world.tsr_x_m()[j]))
    return out


def test_drives_replayed_from_the_memo_equal_drives_stepped_bit_for_bit() -> None:
    replayed, stepped = _world(30.0), _world(30.0)
    for rig in stepped.rigs:
        rig.memo = None
    tsrs = range(4)
    assert _drives(replayed, tsrs) == _drives(stepped, tsrs)
    memo = replayed.rigs[0].memo
    assert len(memo._replays) == 2  # two kinds of drive, stepped once each
    # Another pressure is another drive: it is stepped, and its force differs.
    rated = replayed.run(AdvanceSupport(4, 1, 0.8)).peak_cylinder_force_n
    higher = replayed.run(AdvanceSupport(5, 1, 0.8, 0.15e6)).peak_cylinder_force_n
    assert len(memo._replays) == 3
    assert higher > rated


def test_cutter_and_hold_take_time_without_steps() -> None:
    world = _world(30.0)
    move = world.run(MoveCutter(15.0))
    assert move.duration_s == pytest.approx(15.0 / (3.0 / 60))
    assert world.cutter_y_m == 15.0
    assert world.run(Hold(30.0)).duration_s == 30.0

"""Single-TSR physics against the model, at dt = 0.05 s unless a test says otherwise."""

from __future__ import annotations

import numpy as np
import pytest

from facesim.errors import UserInputError
from facesim.model import breakaway_force
from facesim.physics import TsrWorld
from facesim.physics.validation import drive_force_errors, physics_rows
from facesim.scenario.schema import TsrRobotParams

DT_S = 0.05
P_MAX_PA = 0.205e6


@pytest.mark.parametrize("stribeck", [True, False])
@pytest.mark.parametrize(("support", "pressure_pa"), [(1, 0.1e6), (2, 0.07e6)])
def test_cylinder_force_follows_model_every_step(
    support: int, pressure_pa: float, stribeck: bool
) -> None:
    physics, model, err = drive_force_errors(
        TsrRobotParams(), support, pressure_pa, 0.8, DT_S, stribeck, P_MAX_PA
    )
    assert physics.size == 1200  # 60 s at 0.05 s
    assert err.max() < 0.005
    if stribeck:
        # 4.4 drive: 427.0 → 399.6 kN push, 330.9 → 309.7 kN pull.
        start, plateau = (427.0e3, 399.6e3) if support == 1 else (330.9e3, 309.7e3)
        assert physics[0] == pytest.approx(start, rel=1e-3)
        assert physics[599] == pytest.approx(plateau, rel=1e-3)
    else:
        assert physics[599] == pytest.approx(398.6e3 if support == 1 else 308.9e3, rel=1e-3)


def test_drive_moves_by_the_stroke_and_holds_the_stationary_part() -> None:
    world = TsrWorld(TsrRobotParams(), DT_S, P_MAX_PA)
    result = world.drive(1, 0.8, 0.1e6)
    assert result.travel_m == pytest.approx(0.8, abs=1e-6)
    assert not result.stalled and not result.slipped
    trace = result.trace
    assert trace is not None
    assert np.all(trace.x_m[:, 1] == pytest.approx(trace.x_m[0, 1], abs=1e-9))
    # Margin of support 2 set at 0.2 MPa: fs·N = 1032.9 kN minus at most 427 kN.
    assert trace.stationary_margin_n.min() == pytest.approx(1032.9e3 - 427.0e3, rel=2e-3)
    assert trace.floor_pressure_pa[0].tolist() == pytest.approx([0.1e6, 0.2e6])
    assert trace.roof_pressure_pa[0, 0] == pytest.approx(0.0445e6, rel=1e-2)
    back = world.drive(2, 0.8, 0.07e6)
    assert world.rig.extension_m == pytest.approx(0.0, abs=1e-6)
    assert back.peak_cylinder_force_n == pytest.approx(330.9e3, rel=1e-3)


def test_physics_rows_all_within_half_percent() -> None:
    rows = {r["id"]: r for r in physics_rows(TsrRobotParams(), 0.02e6, P_MAX_PA, DT_S)}
    assert len(rows) == 10
    assert all(r["ok"] for r in rows.values())
    assert rows["breakaway_P22d_0.19"]["first_mover_physics"] == 1
    assert rows["breakaway_P22d_0.1"]["first_mover_physics"] == 2
    assert rows["breakaway_P12d_0.2"]["physics"] == pytest.approx(907.0e3, rel=5e-3)


@pytest.mark.parametrize(
    ("moving", "pressure_pa", "first"),
    [(1, 0.1e6, 1), (1, 0.2e6, 1), (2, 0.1e6, 2), (2, 0.19e6, 1)],
)
def test_breakaway_first_mover(moving: int, pressure_pa: float, first: int) -> None:
    tsr = TsrRobotParams()
    world = TsrWorld(tsr, DT_S, P_MAX_PA)
    world.set_pressure(moving, pressure_pa)
    ramp = world.ramp()
    pressures = {moving: pressure_pa, 3 - moving: 0.2e6}
    expected = float(breakaway_force(tsr.model, first, pressures[first]))
    assert ramp.first_mover == first
    assert ramp.breakaway_force_n == pytest.approx(expected, rel=5e-3)
    assert world.rig.support_1.body.position.x == 0.0  # a ramp restores the parts


def test_pressure_above_window_makes_stationary_part_slip() -> None:
    # P22d = 0.19 MPa is above support 2's window (high 0.1761 MPa with P12s = 0.2):
    # pulling support 2 needs 978.9 kN, support 1 holds only 907.0 kN, so support 1 slides.
    # A strong cylinder is used so that the failure is a slip, not a stall.
    world = TsrWorld(TsrRobotParams(thrust_limit_n=3e6), DT_S, P_MAX_PA)
    world.rig.support_1.body.position = (0.8, 0.0)
    result = world.drive(2, 0.8, 0.19e6)
    trace = result.trace
    assert trace is not None
    assert result.slipped and not result.stalled
    assert trace.slip[0] and trace.slip.all()
    assert result.min_margin_n < 0.0
    assert 907.0e3 < result.peak_cylinder_force_n < 978.9e3
    assert trace.x_m[-1, 0] < 0.8 - 1e-3  # support 1 slid back


def test_stall_at_cylinder_limit() -> None:
    # Support 1 at 0.2 MPa needs 907 kN; the 600 kN thrust limit cannot start it.
    world = TsrWorld(TsrRobotParams(), DT_S, P_MAX_PA)
    result = world.drive(1, 0.8, 0.2e6)
    assert result.stalled
    assert result.peak_cylinder_force_n == pytest.approx(600e3, rel=1e-3)
    assert result.travel_m < 1e-3


def test_bad_input_names_the_field() -> None:
    world = TsrWorld(TsrRobotParams(), DT_S, P_MAX_PA)
    with pytest.raises(UserInputError, match=r"^stroke_m:"):
        world.drive(1, 0.95, 0.1e6)
    with pytest.raises(UserInputError, match=r"^stroke_m:"):
        world.drive(2, 0.5, 0.07e6)  # the cylinder is closed: nothing to pull
    with pytest.raises(UserInputError, match=r"^support_1_pressure_pa:"):
        world.drive(1, 0.8, 0.21e6)
    with pytest.raises(UserInputError, match=r"^support_2_pressure_pa:"):
        world.set_pressure(2, -1.0)
    with pytest.raises(UserInputError, match=r"^dt_s:"):
        TsrWorld(TsrRobotParams(), 0.0)

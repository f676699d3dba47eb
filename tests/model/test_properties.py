"""Hypothesis properties of the force model."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from facesim import model as m

P = m.TsrParams.paper()
speeds = st.floats(-1.0, 1.0, allow_nan=False)
pressures = st.floats(0.02e6, 0.5e6, allow_nan=False)


@given(v1=speeds, v2=speeds)
def test_stribeck_bounded_and_falls_with_speed(v1: float, v2: float) -> None:
    f1, f2 = m.stribeck(v1, 0.3, 0.28, 0.01), m.stribeck(v2, 0.3, 0.28, 0.01)
    assert 0.28 <= f1 <= 0.3
    if abs(v1) < abs(v2):
        assert f1 >= f2


@given(support=st.sampled_from([1, 2]), p=pressures, v=speeds, a=st.floats(0, 1.0))
def test_drive_force_at_least_dynamic_friction(support: int, p: float, v: float, a: float) -> None:
    q_roof, q_floor = m.loads(P, support, p)
    assert m.drive_force(P, support, p, v, a) >= P.fd * (q_roof + q_floor) * (1 - 1e-12)


@given(moving=st.sampled_from([1, 2]), p1=pressures, p2=pressures)
def test_window_high_rises_with_stationary_pressure(moving: int, p1: float, p2: float) -> None:
    lo, hi = sorted((p1, p2))
    w_lo = m.pressure_window(P, moving, lo, 0.02e6, 1e9, 0.2)
    w_hi = m.pressure_window(P, moving, hi, 0.02e6, 1e9, 0.2)
    assert w_hi.high >= w_lo.high
    assert w_hi.low == w_lo.low


@settings(max_examples=50)
@given(
    ps=st.lists(pressures, min_size=1, max_size=20),
    vs=st.lists(speeds, min_size=1, max_size=20),
    supports=st.lists(st.sampled_from([1, 2]), min_size=1, max_size=20),
)
def test_vectorised_equals_elementwise(ps: list, vs: list, supports: list) -> None:
    n = min(len(ps), len(vs), len(supports))
    p, v, s = np.array(ps[:n]), np.array(vs[:n]), np.array(supports[:n])
    vec = m.drive_force(P, s, p, v, 0.01)
    one = [
        m.drive_force(P, int(si), float(pi), float(vi), 0.01)
        for si, pi, vi in zip(s, p, v, strict=True)
    ]
    np.testing.assert_allclose(vec, one, rtol=1e-12)
    win = m.pressure_window(P, s, p, 0.02e6, 0.205e6, 0.2)
    for i in range(n):
        wi = m.pressure_window(P, int(s[i]), float(p[i]), 0.02e6, 0.205e6, 0.2)
        assert win.low[i] == pytest.approx(wi.low)
        assert win.high[i] == pytest.approx(wi.high)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"m1": -1.0}, "m1"),
        ({"m2": 0.0}, "m2"),
        ({"S11": 0.0}, "S11"),
        ({"S22": -3.0}, "S22"),
        ({"fs": 0.2, "fd": 0.28}, "fs"),
        ({"v_st": 0.0}, "v_st"),
        ({"m1": float("nan")}, "m1"),
        ({"fd": float("inf")}, "fd"),
    ],
)
def test_bad_parameters_name_themselves(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        m.TsrParams(**kwargs)


def test_bad_arguments_name_themselves() -> None:
    with pytest.raises(ValueError, match="support"):
        m.loads(P, 3, 0.1e6)
    with pytest.raises(ValueError, match="floor_pressure_pa"):
        m.loads(P, 1, float("nan"))
    with pytest.raises(ValueError, match="floor_pressure_pa"):
        m.drive_force(P, 1, np.array([0.1e6, np.nan]), 0.0, 0.0)
    with pytest.raises(ValueError, match="v_st"):
        m.stribeck(0.0, 0.3, 0.28, -0.01)
    with pytest.raises(ValueError, match="fs"):
        m.stribeck(0.0, 0.2, 0.28, 0.01)

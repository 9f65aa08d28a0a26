"""Pressure and deflection profiles of chapter 5."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.integrate import trapezoid

from piezo_analysis.tire_models import (
    beam_deflection,
    beam_parabola_coefficients,
    beam_peak_position,
    beam_sliding_start_from_peak,
    parabolic_brush_deflection,
    parabolic_pressure,
    sliding_parameter_theta,
    sliding_start,
    uniform_brush_deflection,
    uniform_brush_max_deflection,
    uniform_pressure,
)


@given(two_a=st.floats(0.02, 0.2), x_s_fraction=st.floats(0.01, 0.95),
       slip_deg=st.floats(0.5, 20.0))
@settings(max_examples=60, deadline=None)
def test_beam_parabola_meets_boundary_conditions(two_a, x_s_fraction, slip_deg):
    # eq. 5.19-5.21 satisfy y2(2a) = 0, y2(x_s) = S x_s, y2'(x_s) = S.
    x_s = x_s_fraction * two_a
    slip = np.radians(slip_deg)
    a1, a2, a3 = beam_parabola_coefficients(two_a, x_s, slip)
    s = np.tan(slip)
    assert a1 * two_a**2 + a2 * two_a + a3 == pytest.approx(0.0, abs=1e-12 * two_a)
    assert a1 * x_s**2 + a2 * x_s + a3 == pytest.approx(s * x_s, rel=1e-9)
    assert 2 * a1 * x_s + a2 == pytest.approx(s, rel=1e-9)


@given(x_s_fraction=st.floats(0.0, 0.95))
@settings(max_examples=40, deadline=None)
def test_beam_peak_position_and_its_inverse(x_s_fraction):
    two_a = 0.09
    x_s = x_s_fraction * two_a
    x = np.linspace(0.0, two_a, 90001)
    y = beam_deflection(x, two_a, np.radians(6.0), x_s)
    x_max = beam_peak_position(two_a, x_s)
    assert x[np.argmax(y)] == pytest.approx(x_max, abs=2e-6)
    assert two_a / 2 <= x_max <= two_a
    assert beam_sliding_start_from_peak(two_a, x_max) == pytest.approx(x_s, abs=1e-9)


def test_beam_is_linear_in_static_region_and_zero_outside():
    x = np.array([-0.01, 0.0, 0.02, 0.05, 0.09, 0.1])
    y = beam_deflection(x, 0.09, np.radians(4.0), 0.06)
    assert y[0] == 0.0 and y[-1] == 0.0 and y[1] == 0.0
    assert y[2] == pytest.approx(np.tan(np.radians(4.0)) * 0.02, rel=1e-12)
    assert y[3] == pytest.approx(np.tan(np.radians(4.0)) * 0.05, rel=1e-12)
    assert y[4] == pytest.approx(0.0, abs=1e-15)
    assert np.isnan(beam_sliding_start_from_peak(0.09, 0.04))


def test_beam_whole_patch_sliding_keeps_leading_slope_and_skew_moves_peak_forward():
    two_a, slip = 0.09, np.radians(12.0)
    x = np.linspace(0.0, two_a, 9001)
    plain = beam_deflection(x, two_a, slip, -0.01)
    skewed = beam_deflection(x, two_a, slip, -0.01, sliding_skew=0.3)
    assert plain == pytest.approx(np.tan(slip) * x * (two_a - x) / two_a, abs=1e-15)
    assert x[np.argmax(plain)] == pytest.approx(two_a / 2, abs=1e-5)
    assert x[np.argmax(skewed)] < 0.45 * two_a
    assert (skewed[1] / x[1]) == pytest.approx(np.tan(slip), rel=1e-3)
    with pytest.raises(ValueError, match="below the patch length"):
        beam_deflection(x, two_a, slip, two_a)


@given(skew=st.floats(-1.0, 1.0))
@settings(max_examples=30, deadline=None)
def test_parabolic_pressure_carries_the_vertical_load(skew):
    # eq. 5.8: 2b * integral of p over the patch = F_z, for any skew.
    two_a, half_width, fz = 0.09, 0.025, 174.75
    x = np.linspace(0.0, two_a, 20001)
    p = parabolic_pressure(x, two_a, fz, half_width, skew)
    assert 2 * half_width * trapezoid(p, x) == pytest.approx(fz, rel=1e-6)
    assert parabolic_pressure(two_a / 2, two_a, fz, half_width) == pytest.approx(
        3 * fz / (8 * 0.045 * half_width))
    assert uniform_pressure(fz, two_a, half_width) == pytest.approx(fz / (two_a * 0.05))


def test_parabolic_brush_starts_sliding_at_eq_5_16():
    two_a, slip, fz, mu, bk = 0.09, np.radians(4.0), 174.75, 1.0, 200000.0
    theta = sliding_parameter_theta(two_a, bk, mu, fz)
    assert theta == pytest.approx(4 * 0.045**2 * bk / (3 * mu * fz))
    x_s = sliding_start(two_a, theta, slip)
    x = np.linspace(0.0, two_a, 90001)
    d = parabolic_brush_deflection(x, two_a, slip, theta)
    static = np.tan(slip) * x
    departs = x[np.flatnonzero(static - d > 1e-12)[0]]
    assert departs == pytest.approx(x_s, abs=2e-6)
    sliding = x * (two_a - x) / (two_a * theta)
    assert d[x > x_s + 1e-4] == pytest.approx(sliding[x > x_s + 1e-4], rel=1e-12)


def test_parabolic_brush_slides_everywhere_when_theta_s_exceeds_one():
    two_a, slip = 0.09, np.radians(12.0)
    theta = 1.2 / np.tan(slip)
    assert sliding_start(two_a, theta, slip) < 0.0
    x = np.linspace(0.0, two_a, 1001)
    d = parabolic_brush_deflection(x, two_a, slip, theta)
    assert d == pytest.approx(x * (two_a - x) / (two_a * theta), abs=1e-15)


def test_uniform_brush_saturates_at_d_max():
    # eq. 5.3-5.5: d_max = mu F_z / (c 2a) and x_s = d_max / S.
    d_max = uniform_brush_max_deflection(0.8, 174.75, 2.0e6, 0.09)
    assert d_max == pytest.approx(0.8 * 174.75 / (2.0e6 * 0.09))
    slip = np.radians(8.0)
    x = np.linspace(0.0, 0.09, 9001)
    d = uniform_brush_deflection(x, 0.09, slip, d_max)
    x_s = d_max / np.tan(slip)
    assert d[x < x_s] == pytest.approx(np.tan(slip) * x[x < x_s])
    assert np.all(d[x > x_s] == d_max)

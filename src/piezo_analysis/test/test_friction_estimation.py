"""Slip map (section 8.1), bk calibration and mu (eq. 5.24), F_z (eq. 6.1)."""

import numpy as np
import pytest

from piezo_analysis.errors import CalibrationError
from piezo_analysis.friction_estimation import (
    SlipMap,
    calibrate_bk,
    calibrate_slip_map,
    estimate_mu,
    theta_from_sliding_start,
)
from piezo_analysis.tire_models import sliding_parameter_theta, sliding_start
from piezo_analysis.vertical_load import pound_force_to_newtons, wheel_vertical_force_n


def test_default_slip_map_is_the_reports_and_mirrors_positive_alpha():
    m = SlipMap()
    assert m.slip_deg(-60.4243) == pytest.approx(0.14 * 60.4243 - 4.0)
    assert m.slip_deg(64.4914) == pytest.approx(0.14 * 64.4914 - 4.0)
    assert m.slip_deg(0.0) == pytest.approx(-4.0)


def test_slip_map_calibration_recovers_a_line_and_rejects_degenerate_data():
    alphas = [-40.0, -70.0, -100.0]
    m = calibrate_slip_map(alphas, [0.1 * 40 - 1, 0.1 * 70 - 1, 0.1 * 100 - 1])
    assert m.a_deg_per_v_per_m == pytest.approx(0.1)
    assert m.b_deg == pytest.approx(1.0)
    with pytest.raises(CalibrationError):
        calibrate_slip_map([-60.0], [4.0])
    with pytest.raises(CalibrationError):
        calibrate_slip_map([-60.0, 60.0], [4.0, 8.0])
    with pytest.raises(CalibrationError):
        calibrate_slip_map([-60.0, float("nan")], [4.0, 8.0])


def test_bk_calibration_and_mu_estimate_invert_eq_5_24():
    two_a, fz, bk, slip = 0.09, 174.75, 190000.0, np.radians(4.0)
    for mu in (1.0, 0.62, 0.3):
        x_s = sliding_start(two_a, sliding_parameter_theta(two_a, bk, mu, fz), slip)
        assert theta_from_sliding_start(x_s, two_a, slip) == pytest.approx(
            sliding_parameter_theta(two_a, bk, mu, fz))
        assert estimate_mu(x_s, two_a, slip, fz, bk) == pytest.approx(mu, rel=1e-12)
        assert calibrate_bk(x_s, two_a, slip, fz, mu) == pytest.approx(bk, rel=1e-12)


def test_mu_is_nan_where_eq_5_24_has_no_solution():
    assert np.isnan(estimate_mu(0.09, 0.09, np.radians(4.0), 174.75, 1e5))
    assert np.isnan(estimate_mu(0.05, 0.09, 0.0, 174.75, 1e5))
    assert np.isnan(estimate_mu(float("nan"), 0.09, np.radians(4.0), 174.75, 1e5))
    with pytest.raises(CalibrationError):
        calibrate_bk(-0.01, 0.09, np.radians(4.0), 174.75)
    with pytest.raises(CalibrationError):
        calibrate_bk(0.05, 0.09, np.radians(-4.0), 174.75)


def test_bk_recomputed_from_the_stated_inputs_disagrees_with_the_printed_value():
    # Section 8.1: x_s = 0.0715 m, 2a = 0.09 m, S = tan 4 deg, F_z = 173.25 N, mu = 1.
    bk = calibrate_bk(0.0715, 0.09, np.radians(4.0), 173.25, 1.0)
    assert bk == pytest.approx(188623.14, rel=1e-6)
    assert abs(bk - 38234.26) > 1e5
    # The printed 38234.26 is what a = 0.09 m (the full length in place of the half
    # length) together with x_s = 0.075 m gives.
    theta = (1 - 0.075 / 0.09) / np.tan(np.radians(4.0))
    assert 3 * 173.25 * theta / (4 * 0.09**2) == pytest.approx(38234.26, rel=1e-5)


def test_vertical_force_from_eq_6_1_and_the_printed_values():
    f100 = wheel_vertical_force_n(pound_force_to_newtons(100.0))
    f80 = wheel_vertical_force_n(pound_force_to_newtons(80.0))
    assert f100 == pytest.approx(174.75, abs=0.01)
    assert f80 == pytest.approx(139.80, abs=0.01)
    # The printed 173.25 N and 138.6 N are eq. 6.1 with W = 441 N and 352.8 N,
    # i.e. 45 kg and 36 kg at 9.8 m/s^2, not 100 lb and 80 lb.
    assert wheel_vertical_force_n(45 * 9.8) == pytest.approx(173.25)
    assert wheel_vertical_force_n(36 * 9.8) == pytest.approx(138.6)

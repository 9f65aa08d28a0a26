"""g(x) of eq. 7.5, its peak (eq. 7.12-7.13) and the worked example of section 7.4."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from piezo_analysis.lateral_profile import (
    fit_lateral_profile,
    lateral_fit_function,
    peak_fraction,
    peak_position,
    sliding_start_from_beta,
)
from piezo_analysis.tire_models import beam_deflection

# Section 7.4 / Fig. 7.8: linear to x = 7 with slope 2.857, parabolic to 2a = 10.
EXAMPLE_TWO_A = 10.0
EXAMPLE_X_S = 7.0
EXAMPLE_SLOPE = 2.857


def example_profile(samples: int = 1001) -> tuple[np.ndarray, np.ndarray]:
    x = np.linspace(0.0, EXAMPLE_TWO_A, samples)
    return x, beam_deflection(x, EXAMPLE_TWO_A, np.arctan(EXAMPLE_SLOPE), EXAMPLE_X_S)


def test_worked_example_fit_recovers_alpha_and_beta():
    x, y = example_profile()
    fit = fit_lateral_profile(x, y, EXAMPLE_TWO_A)
    # Report: alpha = 3.4334, beta = 7.7704.
    assert fit.alpha == pytest.approx(3.4334, abs=0.005)
    assert fit.beta == pytest.approx(7.7704, abs=0.01)


def test_worked_example_peak_and_sliding_start():
    # Report: x_max = 7.514 from the cubic, then x_s = 7.0908 (from the rounded x_max).
    assert peak_position(7.7704, EXAMPLE_TWO_A) == pytest.approx(7.514, abs=5e-4)
    assert sliding_start_from_beta(7.7704, EXAMPLE_TWO_A) == pytest.approx(7.0908, abs=1e-3)
    x, y = example_profile()
    fit = fit_lateral_profile(x, y, EXAMPLE_TWO_A)
    assert sliding_start_from_beta(fit.beta, EXAMPLE_TWO_A) == pytest.approx(7.09, abs=0.01)


def test_worked_example_fit_does_not_depend_on_sampling():
    coarse = fit_lateral_profile(*example_profile(101), EXAMPLE_TWO_A)
    fine = fit_lateral_profile(*example_profile(4001), EXAMPLE_TWO_A)
    assert coarse.alpha == pytest.approx(fine.alpha, abs=1e-3)
    assert coarse.beta == pytest.approx(fine.beta, abs=1e-2)


@given(alpha=st.floats(-300, 300).filter(lambda a: abs(a) > 1e-3),
       beta=st.floats(1e-3, 100.0), two_a=st.floats(0.01, 10.0))
@settings(max_examples=60, deadline=None)
def test_slope_at_leading_edge_is_alpha(alpha, beta, two_a):
    # eq. 7.8-7.9: dy/dx at x = 0 equals alpha, whatever beta and 2a.
    h = two_a * 1e-7
    slope = lateral_fit_function(h, two_a, alpha, beta) / h
    assert slope == pytest.approx(alpha, rel=1e-4)


@given(beta=st.floats(0.05, 60.0))
@settings(max_examples=60, deadline=None)
def test_cubic_root_is_the_peak_of_g(beta):
    u = np.linspace(0.0, 1.0, 200001)
    g = lateral_fit_function(u, 1.0, 1.0, beta)
    assert peak_fraction(beta) == pytest.approx(u[np.argmax(g)], abs=2e-5)


def test_beta_one_peaks_at_the_patch_centre_and_below_one_has_no_static_region():
    assert peak_fraction(1.0) == pytest.approx(0.5, abs=1e-12)
    assert sliding_start_from_beta(1.0, 0.09) == pytest.approx(0.0, abs=1e-6)
    assert np.isnan(sliding_start_from_beta(0.5, 0.09))
    # beta -> 0 limit: root of y^3 + 2y - 1 = 0.
    assert peak_fraction(1e-9) == pytest.approx(0.4533976515, abs=1e-8)
    assert 0.98 < peak_fraction(1e3) < 1.0


def test_fit_of_g_itself_is_exact_with_noise_free_data():
    x = np.linspace(0.0, 0.09, 240)
    for beta in (0.2, 1.5, 11.3456):
        y = lateral_fit_function(x, 0.09, -60.4243, beta)
        fit = fit_lateral_profile(x, y, 0.09)
        assert fit.alpha == pytest.approx(-60.4243, rel=1e-6)
        assert fit.beta == pytest.approx(beta, rel=1e-5)
        assert fit.rms_residual < 1e-9

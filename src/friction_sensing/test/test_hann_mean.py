"""Hann-weighted moving mean and variance (section 1.4.2)."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.hann_mean import HannMeanConfig, HannMovingMean, MovingStats
from friction_sensing.sliding_sums import hann_weights

from batch_checks import assert_split_invariant

FS = 400.0
RNG = np.random.default_rng(21)


def direct_stats(x, end, weights):
    """Weighted mean and variance of the window ending at ``end``, skipping NaNs."""
    segment = x[max(0, end - weights.size + 1) : end + 1][::-1]
    w = weights[: segment.size]
    ok = np.isfinite(segment)
    mean = np.sum(w[ok] * segment[ok]) / np.sum(w[ok])
    return mean, np.sum(w[ok] * (segment[ok] - mean) ** 2) / np.sum(w[ok])


def test_mean_and_variance_match_direct_weighted_formulas():
    x = RNG.normal(1500.0, 120.0, 3000)
    x[1200:1230] = np.nan
    stats = MovingStats(64).process(x)
    w = hann_weights(64)
    for end in (10, 63, 1210, 1229, 2999):
        mean, variance = direct_stats(x, end, w)
        assert stats.mean[end] == pytest.approx(mean, rel=1e-12)
        assert stats.variance[end] == pytest.approx(variance, rel=1e-9)
    assert stats.count[1229] == 64 - 30
    assert stats.coverage[2999] == pytest.approx(1.0, abs=1e-12)


def test_empty_window_holds_last_values_and_reports_zero_coverage():
    x = np.r_[np.full(100, 5.0), np.full(300, np.nan), np.full(10, 7.0)]
    stats = MovingStats(50).process(x)
    assert np.all(stats.mean[150:400] == 5.0)
    assert np.all(stats.variance[150:400] == 0.0)
    assert np.all(stats.coverage[150:400] == 0.0)
    assert stats.mean[-1] == pytest.approx(7.0, abs=1e-9)


def test_step_response_crosses_half_at_the_window_centre():
    # A symmetric window passes half of a step after (m - 1) / 2 samples.
    m = 101
    x = np.r_[np.zeros(500), np.ones(500)]
    mean = HannMovingMean(HannMeanConfig(window_s=m / FS), FS).process(x)
    assert np.argmax(mean >= 0.5) - 500 == (m - 1) // 2
    assert mean[500 + m - 1] == pytest.approx(1.0, abs=1e-9)
    assert mean[500 + m - 2] < 1.0 - 1e-6


def test_white_noise_variance_reduction_is_the_kish_factor():
    m = 100
    noise = RNG.standard_normal(400_000)
    mean = MovingStats(m).process(noise).mean[m:]
    w = hann_weights(m)
    expected = np.sqrt(np.sum(w**2)) / np.sum(w)
    assert mean.std() == pytest.approx(expected, rel=0.03)


@settings(max_examples=40, deadline=None)
@given(cuts=st.lists(st.integers(0, 2500), max_size=12).map(sorted))
def test_batch_split_invariance(cuts):
    x = RNG.normal(1500.0, 100.0, 2500)
    x[[5, 800, 801, 1600]] = np.nan
    assert_split_invariant(lambda: MovingStats(80), [x], cuts)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=80),
    st.lists(st.booleans(), min_size=80, max_size=80),
)
def test_outputs_are_finite_for_any_input(values, good):
    x = np.array(values)
    stats = MovingStats(16).process(x, np.array(good[: x.size]))
    for field in stats:
        assert np.all(np.isfinite(field))
    assert np.all(stats.variance >= 0.0)


def test_config_rejects_negative_window():
    with pytest.raises(ConfigError, match='window_s'):
        HannMeanConfig(window_s=-0.1)

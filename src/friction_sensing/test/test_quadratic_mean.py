"""Biased quadratic mean filter (eq. 1.4-1.7), mirrored for positive force."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.hann_mean import MovingStats
from friction_sensing.quadratic_mean import (
    BiasedQmfConfig,
    BiasedQuadraticMeanFilter,
    biased_quadratic_mean,
)
from friction_sensing.sliding_sums import hann_weights

from batch_checks import assert_split_invariant

FS = 400.0


def coupled_signal(seconds, level, bias, seed):
    """Force whose mean falls as its variance rises, exactly as eq. 1.7 says."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    sigma = 100.0 * (1 + 0.5 * np.sin(2 * np.pi * 0.3 * t) + 0.2 * np.sin(2 * np.pi * 0.11 * t))
    mean = np.sqrt((level + bias) ** 2 - sigma**2) - bias
    return mean + sigma * rng.standard_normal(t.size)


@pytest.mark.parametrize('bias', [0.0, 350.0, -400.0, 1e5])
def test_identity_eq_1_5_1_6_against_direct_eq_1_4(bias):
    rng = np.random.default_rng(5)
    x = rng.normal(1200.0, 150.0, 600)
    m = 100
    config = BiasedQmfConfig(
        window_s=m / FS, initial_bias_n=bias, adapt_bias=False, bias_min_n=-1e6, bias_max_n=1e6
    )
    out = BiasedQuadraticMeanFilter(config, FS).process(x).force_n
    w = hann_weights(m)
    for end in (m - 1, 250, 599):
        window = x[end - m + 1 : end + 1][::-1]
        direct = np.sqrt(np.sum(w * (window + bias) ** 2) / np.sum(w)) - bias  # mirrored 1.4
        assert out[end] == pytest.approx(direct, rel=1e-9)



@settings(max_examples=60, deadline=None)
@given(
    level=st.floats(100.0, 3000.0), spread=st.floats(0.0, 500.0),
    bias=st.floats(-1e4, 1e4), m=st.integers(4, 120), seed=st.integers(0, 2**32 - 1),
)
def test_identity_holds_for_any_signal_and_bias(level, spread, bias, m, seed):
    """Eq. 1.5/1.6 (mean and variance sums) equal eq. 1.4 evaluated directly."""
    x = np.random.default_rng(seed).normal(level, spread, m + 50)
    config = BiasedQmfConfig(
        window_s=m / FS, initial_bias_n=bias, adapt_bias=False, bias_min_n=-1e6, bias_max_n=1e6
    )
    out = BiasedQuadraticMeanFilter(config, FS).process(x).force_n
    w = hann_weights(m)
    for end in (m - 1, m + 49):
        window = x[end - m + 1 : end + 1][::-1]
        direct = np.sqrt(np.sum(w * (window + bias) ** 2) / np.sum(w)) - bias  # mirrored 1.4
        assert out[end] == pytest.approx(direct, rel=1e-7, abs=1e-7 * (level + abs(bias)))

def test_stable_form_equals_naive_form():
    mean = np.array([1200.0, 300.0, -50.0, 0.0, 10.0])
    variance = np.array([1e4, 0.0, 400.0, 0.0, 25.0])
    bias = np.array([200.0, 0.0, -10.0, 0.0, -10.0])
    naive = np.sqrt(variance + (mean + bias) ** 2) - bias
    np.testing.assert_allclose(biased_quadratic_mean(mean, variance, bias), naive, rtol=1e-12)


def test_bias_adapts_to_the_eq_1_7_bias_of_the_signal():
    x = coupled_signal(300.0, 1000.0, -500.0, seed=3)
    config = BiasedQmfConfig(initial_bias_n=100.0, bias_min_n=-900.0)
    out = BiasedQuadraticMeanFilter(config, FS).process(x)
    late = out.bias_n[int(100 * FS) :]
    # 15 % of A + K = 500 N; the estimate is biased slightly towards the mean filter
    # (noise in the window variance attenuates the regression slope).
    assert late.mean() == pytest.approx(-500.0, abs=75.0)


def test_adapted_qmf_removes_the_mean_variance_oscillation():
    x = coupled_signal(300.0, 1000.0, -500.0, seed=4)
    config = BiasedQmfConfig(initial_bias_n=100.0, bias_min_n=-900.0)
    qmf = BiasedQuadraticMeanFilter(config, FS).process(x).force_n
    mean = MovingStats(100).process(x).mean
    late = slice(int(100 * FS), None)
    qmf_error = np.sqrt(np.mean((qmf[late] - 1000.0) ** 2))
    mean_error = np.sqrt(np.mean((mean[late] - 1000.0) ** 2))
    assert qmf_error < 0.75 * mean_error


def test_bias_stays_initial_without_variance_oscillation():
    x = 1000.0 + 50.0 * np.random.default_rng(6).standard_normal(int(60 * FS))
    config = BiasedQmfConfig(initial_bias_n=300.0, bias_prior_variance_std_n2=5000.0)
    out = BiasedQuadraticMeanFilter(config, FS).process(x)
    assert np.all(np.abs(out.bias_n - 300.0) < 30.0)


def test_step_response_with_fixed_bias():
    m = 100
    x = np.r_[np.full(400, 1500.0), np.full(400, 500.0)]
    config = BiasedQmfConfig(window_s=m / FS, initial_bias_n=1e4, adapt_bias=False, bias_max_n=1e5)
    y = BiasedQuadraticMeanFilter(config, FS).process(x).force_n
    # With K >> sigma the filter is a Hann mean: half way after (m - 1) / 2 samples,
    # the variance term lifts the output slightly while the window straddles the step.
    half = np.argmax(y < 1000.0) - 400
    assert (m - 1) // 2 - 2 <= half <= (m - 1) // 2 + 3
    assert y[-1] == pytest.approx(500.0, abs=1e-6)


@settings(max_examples=30, deadline=None)
@given(cuts=st.lists(st.integers(0, 4000), max_size=10).map(sorted))
def test_batch_split_invariance_with_adaptation(cuts):
    x = coupled_signal(10.0, 1000.0, -500.0, seed=7)
    x[[100, 2000, 2001]] = np.nan
    config = BiasedQmfConfig(bias_min_n=-900.0, bias_time_constant_s=5.0)
    assert_split_invariant(lambda: BiasedQuadraticMeanFilter(config, FS), [x], cuts)


def test_flagged_samples_are_skipped():
    rng = np.random.default_rng(8)
    x = rng.normal(1200.0, 100.0, 2000)
    good = np.ones(2000, bool)
    good[1000:1040] = False
    corrupted = x.copy()
    corrupted[1000:1040] = 5e4
    config = BiasedQmfConfig(adapt_bias=False, initial_bias_n=200.0)
    out = BiasedQuadraticMeanFilter(config, FS).process(corrupted, good).force_n
    stats = MovingStats(100).process(np.where(good, x, np.nan))
    expected = np.sqrt(stats.variance + (stats.mean + 200.0) ** 2) - 200.0
    np.testing.assert_allclose(out, expected, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1e300, 1e300), min_size=1, max_size=200))
def test_output_is_finite_for_any_finite_input(values):
    config = BiasedQmfConfig(
        window_s=0.02, bias_time_constant_s=1.0, bias_detrend_s=0.5, bias_smoothing_s=0.1
    )
    out = BiasedQuadraticMeanFilter(config, FS).process(np.array(values))
    assert np.all(np.isfinite(out.force_n))
    assert np.all(np.isfinite(out.bias_n))


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [
        ({'window_s': -1.0}, 'window_s'),
        ({'initial_bias_n': -5.0}, 'initial_bias_n'),
        ({'bias_detrend_s': 100.0}, 'bias_smoothing_s < bias_detrend_s'),
        ({'adapt_bias': 1}, 'adapt_bias'),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        BiasedQmfConfig(**kwargs)

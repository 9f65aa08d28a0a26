"""mu = F_lat / F_N (eq. 1.1) and its standard error."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.friction import FrictionConfig, FrictionEstimator

FS = 400.0


def test_mu_is_force_over_normal_force():
    config = FrictionConfig(normal_force_n=2000.0, smoothing_time_constant_s=0.0)
    force = np.array([1200.0, 600.0])
    out = FrictionEstimator(config, FS).process(force, force)
    np.testing.assert_allclose(out.mu, [0.6, 0.3], rtol=1e-15)


def test_published_mu_is_an_exponential_mean_over_good_samples():
    force = np.r_[np.full(400, 1200.0), np.full(1200, 600.0)]
    good = np.ones(force.size, bool)
    good[800:900] = False
    force_with_garbage = force.copy()
    force_with_garbage[800:900] = 5000.0
    out = FrictionEstimator(FrictionConfig(), FS).process(force_with_garbage, force, good)
    assert out.mu[399] == pytest.approx(0.8, rel=1e-12)
    weights = np.exp(-np.arange(600)[::-1] / (0.5 * FS))  # time constant 0.5 s
    expected = np.dot(weights, force[:600] / 1500.0) / weights.sum()
    assert out.mu[599] == pytest.approx(expected, rel=1e-9)
    assert out.mu[-1] == pytest.approx(0.4, abs=1e-3)
    np.testing.assert_allclose(out.mu[800:900], out.mu[799], rtol=1e-12)  # bad: no weight


def test_sigma_is_the_standard_error_of_the_window_mean():
    raw = 1200.0 + 150.0 * np.random.default_rng(1).standard_normal(40_000)
    out = FrictionEstimator(FrictionConfig(), FS).process(np.full(raw.size, 1200.0), raw)
    expected = 150.0 / 1500.0 / np.sqrt(200)  # 0.5 s window = 200 samples
    assert np.median(out.mu_sigma[200:]) == pytest.approx(expected, rel=0.03)


def test_sigma_is_held_without_enough_good_samples():
    raw = 1200.0 + 150.0 * np.random.default_rng(2).standard_normal(1000)
    good = np.ones(1000, bool)
    good[500:] = False
    out = FrictionEstimator(FrictionConfig(), FS).process(raw, raw, good)
    assert np.all(out.mu_sigma[699:] == out.mu_sigma[698])
    assert np.all(out.mu_sigma[:1] == 0.0)


@settings(max_examples=30, deadline=None)
@given(cuts=st.lists(st.integers(0, 1500), max_size=10).map(sorted))
def test_batch_split_invariance(cuts):
    raw = 1200.0 + 150.0 * np.random.default_rng(3).standard_normal(1500)
    raw[10] = np.nan
    whole = FrictionEstimator(FrictionConfig(), FS).process(raw, raw)
    stage = FrictionEstimator(FrictionConfig(), FS)
    parts = [stage.process(r, r) for r in np.split(raw, cuts)]
    np.testing.assert_allclose(
        np.concatenate([p.mu_sigma for p in parts]), whole.mu_sigma, rtol=1e-9
    )


def test_config_rejects_non_positive_normal_force():
    with pytest.raises(ConfigError, match='normal_force_n'):
        FrictionConfig(normal_force_n=0.0)

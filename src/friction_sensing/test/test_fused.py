"""Fused filter: Hann mean plus the speed-aware biased-QMF variance term."""

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.fused import FusedConfig, FusedFilter
from friction_sensing.hann_mean import MovingStats
from friction_sensing.quadratic_mean import biased_quadratic_mean

FS = 400.0


def test_constant_force_passes_unchanged():
    out = FusedFilter(FusedConfig(), FS).process(np.full(400, 1200.0), np.full(400, 13.4))
    np.testing.assert_allclose(out.force_n, 1200.0, rtol=1e-12)
    assert np.all(out.correction_n == 0.0)


def test_output_is_mean_plus_speed_scaled_variance_term():
    rng = np.random.default_rng(1)
    x = 1100.0 + 300.0 * rng.standard_normal(2000)
    speed = np.where(np.arange(2000) < 1000, 13.4, 26.8)
    config = FusedConfig(window_s=0.15)
    out = FusedFilter(config, FS).process(x, speed)
    stats = MovingStats(60).process(x)
    excess = np.maximum(stats.variance - config.noise_variance_n2, 0.0)
    expected = stats.mean + config.variance_gain * (13.4 / speed) * excess / stats.mean
    np.testing.assert_allclose(out.force_n[60:], expected[60:], rtol=1e-12)
    # twice the speed, half the correction (the relaxation time 1 / v)
    assert np.median(out.correction_n[1100:]) < 0.6 * np.median(out.correction_n[100:1000])


def test_first_order_equals_eq_1_5_with_a_level_proportional_bias():
    # y = m + gamma s^2 / m is eq. 1.5 to first order with K = m (1 / (2 gamma) - 1).
    m, s2, gamma = 1000.0, 100.0**2, 0.8
    qmf = biased_quadratic_mean(np.array([m]), np.array([s2]), m * (1 / (2 * gamma) - 1))[0]
    fused = m + gamma * s2 / m
    assert fused == pytest.approx(qmf, rel=2e-3)


def test_zero_gain_is_the_hann_mean_and_the_term_is_capped():
    rng = np.random.default_rng(2)
    x = 800.0 + 400.0 * rng.standard_normal(1200)
    speed = np.full(1200, 1.0)  # below min_speed: counted as min_speed_mps
    plain = FusedFilter(FusedConfig(variance_gain=0.0), FS).process(x, speed)
    np.testing.assert_allclose(plain.force_n, MovingStats(60).process(x).mean, rtol=1e-12)
    capped = FusedFilter(FusedConfig(max_correction=0.1), FS).process(x, speed)
    assert np.all(capped.correction_n <= 0.1 * np.maximum(capped.mean_n, 0.0) + 1e-9)
    negative = FusedFilter(FusedConfig(), FS).process(np.full(100, -50.0), np.full(100, 10.0))
    assert np.all(negative.correction_n == 0.0)


def test_bad_samples_get_no_weight():
    x = np.full(800, 1000.0)
    good = np.ones(800, bool)
    x[300:320] = 1e12
    good[300:320] = False
    out = FusedFilter(FusedConfig(), FS).process(x, np.full(800, 10.0), good)
    np.testing.assert_allclose(out.force_n, 1000.0, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(cuts=st.lists(st.integers(0, 3000), max_size=8).map(sorted))
def test_batch_split_invariance(cuts):
    rng = np.random.default_rng(3)
    x = 1000.0 + 350.0 * rng.standard_normal(3000)
    speed = 5.0 + 20.0 * rng.random(3000)
    x[1234] = np.nan
    whole = FusedFilter(FusedConfig(), FS).process(x, speed)
    stage = FusedFilter(FusedConfig(), FS)
    parts = [
        stage.process(a, b) for a, b in zip(np.split(x, cuts), np.split(speed, cuts), strict=True)
    ]
    joined = np.concatenate([p.force_n for p in parts])
    np.testing.assert_allclose(joined, whole.force_n, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [
        ({'window_s': 0.0}, 'fused.window_s'),
        ({'variance_gain': -0.1}, 'fused.variance_gain'),
        ({'reference_speed_mps': 0.0}, 'fused.reference_speed_mps'),
        ({'min_speed_mps': -1.0}, 'fused.min_speed_mps'),
        ({'max_correction': -1.0}, 'fused.max_correction'),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        replace(FusedConfig(), **kwargs)

"""Distance-scheduled smoothing of mu at low speed."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.low_speed import LowSpeedSmoother, LowSpeedSmoothingConfig

FS = 400.0


def test_disabled_and_fast_pass_through():
    rng = np.random.default_rng(0)
    mu = 0.8 + 0.1 * rng.standard_normal(1000)
    off = LowSpeedSmoother(LowSpeedSmoothingConfig(distance_m=0.0), FS)
    np.testing.assert_array_equal(off.process(mu, np.full(1000, 3.0), np.ones(1000, bool)), mu)
    fast = LowSpeedSmoother(LowSpeedSmoothingConfig(distance_m=20.0), FS)
    np.testing.assert_array_equal(fast.process(mu, np.full(1000, 9.0), np.ones(1000, bool)), mu)


def test_low_speed_averages_over_distance():
    rng = np.random.default_rng(1)
    n = 40_000
    mu = 0.8 + 0.1 * rng.standard_normal(n)
    cfg = LowSpeedSmoothingConfig(distance_m=20.0, below_speed_mps=6.0)
    out = LowSpeedSmoother(cfg, FS).process(mu, np.full(n, 4.0), np.ones(n, bool))
    # time constant 20 m / 4 m/s = 5 s: noise down by ~sqrt(2 tau fs)
    assert out[8000:].std() < 0.1 / np.sqrt(2 * 5.0 * FS) * 2.0
    assert abs(out[8000:].mean() - 0.8) < 0.01


def test_bad_samples_get_zero_weight():
    mu = np.full(4000, 0.5)
    good = np.ones(4000, bool)
    mu[1000:1200] = 5.0
    good[1000:1200] = False
    cfg = LowSpeedSmoothingConfig(distance_m=10.0)
    out = LowSpeedSmoother(cfg, FS).process(mu, np.full(4000, 3.0), good)
    np.testing.assert_allclose(out, 0.5, atol=1e-12)


def test_config_validation():
    with pytest.raises(ConfigError):
        LowSpeedSmoothingConfig(distance_m=-1.0)
    with pytest.raises(ConfigError):
        LowSpeedSmoothingConfig(below_speed_mps=0.0)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(1, 300), min_size=1, max_size=12), st.integers(0, 2**31))
def test_batch_split_invariance(cuts, seed):
    rng = np.random.default_rng(seed)
    n = 1500
    mu = 0.6 + 0.2 * rng.standard_normal(n)
    speed = np.repeat(rng.uniform(1.0, 10.0, n // 50 + 1), 50)[:n]
    good = rng.random(n) > 0.1
    cfg = LowSpeedSmoothingConfig(distance_m=8.0, below_speed_mps=6.0)
    whole = LowSpeedSmoother(cfg, FS).process(mu, speed, good)
    split = LowSpeedSmoother(cfg, FS)
    bounds = np.unique(np.clip(np.cumsum(cuts), 0, n))
    parts, start = [], 0
    for stop in [*bounds, n]:
        parts.append(split.process(mu[start:stop], speed[start:stop], good[start:stop]))
        start = stop
    np.testing.assert_allclose(np.concatenate(parts), whole, rtol=0, atol=1e-12)

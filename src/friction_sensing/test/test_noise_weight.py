"""Online noise weight of the weighted CUSUM (``noise_weight``)."""

import numpy as np
import pytest

from friction_sensing.detector_config import ChangeDetectorConfig
from friction_sensing.noise_weight import NoiseWeight

FS = 400.0


def white_mu(spread, seconds, seed, level=0.8):
    return level + spread * np.random.default_rng(seed).standard_normal(int(seconds * FS))


def factors(weight, y, sigma, last_switch=None):
    n = y.size
    return weight.factors(y, np.ones(n, bool), np.full(n, sigma), np.full(n, 0.8),
                          np.arange(n), last_switch)


@pytest.mark.parametrize('ratio', [2.0, 3.0, 4.5])
def test_the_weight_follows_the_spread_in_units_of_s(ratio):
    weight = NoiseWeight(ChangeDetectorConfig(adaptive_noise_window_s=10.0), FS)
    out = factors(weight, white_mu(ratio * 0.02, 60.0, seed=1), 0.02)
    assert out[-1] == pytest.approx(ratio, rel=0.05)


def test_it_never_falls_below_the_configured_gain():
    weight = NoiseWeight(ChangeDetectorConfig(adaptive_noise_window_s=10.0), FS)
    out = factors(weight, white_mu(0.3 * 0.02, 60.0, seed=2), 0.02)
    assert np.all(out == 1.0)


def test_looking_ahead_leaves_the_state_and_commit_takes_the_samples_in():
    weight = NoiseWeight(ChangeDetectorConfig(adaptive_noise_window_s=10.0), FS)
    rough = white_mu(0.06, 20.0, seed=3)
    first = factors(weight, rough, 0.02)
    np.testing.assert_array_equal(factors(weight, rough, 0.02), first)
    weight.commit(rough.size // 2)
    after = factors(weight, rough[rough.size // 2:], 0.02)
    np.testing.assert_allclose(after, first[rough.size // 2:], rtol=1e-9)


def test_samples_just_after_a_switch_do_not_count():
    config = ChangeDetectorConfig(adaptive_noise_window_s=10.0, min_reference_s=1.0)
    rough = white_mu(0.1, 0.9, seed=4)
    out = factors(NoiseWeight(config, FS), rough, 0.02, last_switch=0)
    assert np.all(out == 1.0)
    late = factors(NoiseWeight(config, FS), rough, 0.02, last_switch=-int(FS))
    assert late[-1] > 3.0

"""Butterworth baseline low-pass (section 1.4.1)."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.signal import butter, step

from friction_sensing.butterworth import ButterworthConfig, ButterworthLowPass
from friction_sensing.errors import ConfigError

FS = 400.0


def test_step_delay_matches_the_analog_prototype():
    # 2nd order, 1 Hz: the report's ~200 ms time constant (section 1.4.1).
    x = np.r_[np.zeros(400), np.ones(800)]
    y = ButterworthLowPass(ButterworthConfig(), FS).process(x)
    b, a = butter(2, 2 * np.pi * 1.0, analog=True)
    t, response = step((b, a), T=np.linspace(0, 2, 20001))
    expected_half = t[np.argmax(response >= 0.5)]
    measured_half = (np.argmax(y >= 0.5) - 400) / FS
    assert measured_half == pytest.approx(expected_half, abs=0.005)
    assert 0.15 < measured_half < 0.3
    assert y[-1] == pytest.approx(1.0, abs=1e-3)


def test_white_noise_reduction_matches_noise_bandwidth():
    noise = np.random.default_rng(1).standard_normal(200_000)
    y = ButterworthLowPass(ButterworthConfig(), FS).process(noise)
    # Noise bandwidth of a 2nd order Butterworth: pi fc / (4 sin(pi/4)) = 1.1107 fc.
    expected = np.sqrt(2 * 1.1107 * 1.0 / FS)
    assert y[400:].std() == pytest.approx(expected, rel=0.05)


def test_starts_in_steady_state_on_first_good_sample():
    y = ButterworthLowPass(ButterworthConfig(), FS).process(np.r_[np.nan, np.full(50, 1200.0)])
    assert y[0] == 0.0
    np.testing.assert_allclose(y[1:], 1200.0, rtol=1e-12)


def test_bad_samples_are_held_at_last_good_value():
    rng = np.random.default_rng(2)
    x = 1000 + 50 * rng.standard_normal(2000)
    bad = np.zeros(2000, bool)
    bad[500:520] = True
    bad[900] = True
    corrupted = x.copy()
    corrupted[500:510] = np.nan
    corrupted[510:520] = 1e12  # saturated
    corrupted[900] = 3000.0  # flagged
    held = x.copy()
    held[500:520] = x[499]
    held[900] = x[899]
    out = ButterworthLowPass(ButterworthConfig(), FS).process(
        corrupted, good=~np.isin(np.arange(2000), [900])
    )
    expected = ButterworthLowPass(ButterworthConfig(), FS).process(held)
    np.testing.assert_allclose(out, expected, rtol=1e-12)
    assert np.all(np.isfinite(out))


@settings(max_examples=40, deadline=None)
@given(cuts=st.lists(st.integers(0, 1500), max_size=12).map(sorted))
def test_batch_split_invariance(cuts):
    x = 1000 + 80 * np.random.default_rng(3).standard_normal(1500)
    x[700:705] = np.nan
    whole = ButterworthLowPass(ButterworthConfig(), FS).process(x)
    stage = ButterworthLowPass(ButterworthConfig(), FS)
    split = np.concatenate([stage.process(part) for part in np.split(x, cuts)])
    np.testing.assert_allclose(split, whole, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=60))
def test_output_is_finite_for_any_input(values):
    out = ButterworthLowPass(ButterworthConfig(), FS).process(np.array(values))
    assert np.all(np.isfinite(out))


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [({'order': 0}, 'order'), ({'cutoff_hz': -1.0}, 'cutoff_hz'), ({'order': 2.5}, 'order')],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        ButterworthConfig(**kwargs)


def test_cutoff_above_nyquist_is_rejected():
    with pytest.raises(ConfigError, match='Nyquist'):
        ButterworthLowPass(ButterworthConfig(cutoff_hz=250.0), FS)

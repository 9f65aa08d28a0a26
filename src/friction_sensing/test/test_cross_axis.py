"""Online cross-axis removal: the coupling estimate, what is removed and what is kept."""

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from friction_sensing.cross_axis import CrossAxisCanceller

from batch_checks import assert_split_invariant

FS = 400.0


def accelerometer(seconds, coupling, seed):
    """(lateral, vertical, steering): lateral = steering + coupling * bounce + noise;
    vertical = gravity + 15 Hz bounce + 80 Hz vibration + noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * FS)) / FS
    steering = 1.0 * np.sin(2 * np.pi * 0.2 * t) + 0.3
    envelope = 1.0 + 0.5 * np.sin(2 * np.pi * 0.05 * t)
    bounce = 20.0 * envelope * np.sin(2 * np.pi * 15.0 * t + rng.uniform(0, 6, t.size) * 0.1)
    vertical = 9.81 + bounce + 30.0 * np.sin(2 * np.pi * 80.0 * t) + rng.normal(0, 0.05, t.size)
    lateral = steering + coupling * bounce + rng.normal(0, 0.05, t.size)
    return lateral, vertical, steering


def canceller():
    return CrossAxisCanceller(5.0, 30.0, 20.0, 8, FS)


def test_estimates_the_coupling_and_removes_the_bounce_but_not_the_steering():
    lateral, vertical, steering = accelerometer(60.0, 0.03, seed=1)
    good = np.ones(lateral.size, bool)
    cleaned, coefficient = canceller().process(lateral, vertical, good, good)
    settled = slice(int(20 * FS), None)
    assert np.median(coefficient[settled]) == pytest.approx(0.03, rel=0.05)
    # below 30 Hz, where the steering LPF looks (c times the 80 Hz vibration of the
    # vertical axis is added above, and the 4 Hz LPF of the compensation removes it)
    band = butter(4, 30.0, fs=FS, output='sos')
    before = np.std(sosfiltfilt(band, lateral - steering)[settled])
    after = np.std(sosfiltfilt(band, cleaned - steering)[settled])
    assert before > 0.4 and after < 0.25 * before
    # gravity in the vertical channel and the lateral mean stay where they were
    assert np.mean(cleaned[settled]) == pytest.approx(np.mean(steering[settled]), abs=0.02)


def test_no_coupling_gives_a_coefficient_near_zero():
    lateral, vertical, _ = accelerometer(30.0, 0.0, seed=2)
    good = np.ones(lateral.size, bool)
    _, coefficient = canceller().process(lateral, vertical, good, good)
    assert np.all(np.abs(coefficient[int(10 * FS):]) < 0.002)


def test_bad_samples_are_held_and_the_output_stays_finite_where_the_input_is():
    lateral, vertical, _ = accelerometer(20.0, 0.03, seed=3)
    vertical[1000:1040] = np.nan
    lateral[3000:3004] = np.nan
    cleaned, coefficient = canceller().process(
        lateral, vertical, np.isfinite(lateral), np.isfinite(vertical)
    )
    assert np.all(np.isfinite(coefficient))
    assert np.all(np.isfinite(cleaned[np.isfinite(lateral)]))


def test_batch_split_invariance():
    lateral, vertical, _ = accelerometer(6.0, 0.03, seed=4)
    good = np.ones(lateral.size, bool)
    assert_split_invariant(canceller, [lateral, vertical, good, good], [1, 333, 800, 2047])

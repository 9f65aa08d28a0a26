"""SignalTrack: a causal hold of a curvature source (yaw rate, steering angle) with a
bounded age (steering, report §2.2)."""

import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.signal_track import SignalTrack


def test_each_sample_gets_the_latest_yaw_rate_at_or_before_it_while_fresh():
    track = SignalTrack(max_age_s=0.1)
    track.add(10.00, 0.05)
    track.add(10.01, 0.06)
    out = track.sample(np.array([9.99, 10.0, 10.005, 10.01, 10.11, 10.1101]))
    np.testing.assert_array_equal(out.fresh, [False, True, True, True, True, False])
    np.testing.assert_array_equal(out.value[1:5], [0.05, 0.05, 0.06, 0.06])
    assert np.isnan(out.value[0]) and np.isnan(out.value[5])
    assert track.newest_stamp_s == 10.01


def test_a_yaw_rate_marked_not_usable_is_never_used_and_nothing_before_the_first():
    track = SignalTrack(max_age_s=0.5)
    assert not track.sample(np.array([1.0])).fresh.any()
    assert track.newest_stamp_s is None
    track.add(1.0, 0.1)
    track.add(1.1, float('nan'))
    out = track.sample(np.array([1.05, 1.15]))
    np.testing.assert_array_equal(out.fresh, [True, False])  # no fallback to the older 0.1


def test_a_stamp_going_back_restarts_the_track():
    track = SignalTrack(max_age_s=0.1)
    track.add(100.0, 0.2)
    track.add(5.0, -0.1)
    assert track.restarts == 1
    out = track.sample(np.array([5.05, 100.05]))
    np.testing.assert_array_equal(out.fresh, [True, False])
    assert out.value[0] == -0.1


def test_old_yaw_rates_are_dropped_beyond_the_horizon():
    track = SignalTrack(max_age_s=0.1, horizon_s=1.0)
    for k in range(500):
        track.add(0.01 * k, 0.001 * k)
    assert track.sample(np.array([4.99])).value[0] == pytest.approx(0.499)
    assert not track.sample(np.array([2.0])).fresh[0]  # dropped, not stale data reused


@pytest.mark.parametrize('age', [0.0, -1.0, float('nan')])
def test_the_age_bound_must_be_positive(age):
    with pytest.raises(ConfigError):
        SignalTrack(age)

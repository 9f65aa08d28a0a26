"""Tests of the reading freshness tracker (report §3.2 needs a live pavement temperature)."""

import math

import pytest

from roadwatch_driver.errors import ConfigError
from roadwatch_driver.staleness import FreshnessTracker, RecentGrowth


def test_never_received_is_stale_with_infinite_silence() -> None:
    tracker = FreshnessTracker(timeout_s=2.0)
    assert tracker.last_time_s is None
    assert tracker.silence_s(100.0) == math.inf
    assert not tracker.is_fresh(100.0)


def test_timeout_boundary_and_silence_duration() -> None:
    tracker = FreshnessTracker(timeout_s=2.0)
    tracker.update(10.0)
    assert tracker.silence_s(11.25) == pytest.approx(1.25, abs=1e-12)
    assert tracker.is_fresh(12.0)          # age == timeout: still valid
    assert not tracker.is_fresh(12.001)    # older than timeout: invalid
    assert tracker.silence_s(15.5) == pytest.approx(5.5, abs=1e-12)
    tracker.update(15.0)
    assert tracker.is_fresh(15.5)


def test_out_of_order_stamps_and_clock_before_last() -> None:
    tracker = FreshnessTracker(timeout_s=1.0)
    tracker.update(20.0)
    tracker.update(5.0)
    assert tracker.last_time_s == 20.0
    assert tracker.silence_s(19.0) == 0.0
    tracker.reset()
    assert tracker.silence_s(19.0) == math.inf


@pytest.mark.parametrize('timeout_s', [0.0, -1.0, math.nan, math.inf, True])
def test_invalid_timeout(timeout_s: float) -> None:
    with pytest.raises(ConfigError, match='timeout_s'):
        FreshnessTracker(timeout_s=timeout_s)


def test_recent_growth_counts_a_burst_until_it_leaves_the_window():
    growth = RecentGrowth(5.0)
    assert growth.update(0.0, 0) == 0
    assert growth.update(1.0, 3) == 3
    assert growth.update(4.0, 4) == 4
    assert growth.update(6.0, 4) == 1  # the 0 -> 3 step at 1 s has left the window
    assert growth.update(9.5, 4) == 0
    with pytest.raises(ConfigError):
        RecentGrowth(0.0)

"""The decision as stamped state: unknown until settled, after a start or a restart."""

import numpy as np
import pytest

from friction_sensing.decision_state import Decision, DecisionTracker
from friction_sensing.stream_health import StreamHealth


def batch(low: bool, valid: bool = True, n: int = 10):
    return (np.full(n, int(low), np.uint8), np.full(n, valid), np.full(n, 0.2 if low else 0.8))


def test_unknown_until_enough_valid_samples_then_the_detectors_decision():
    tracker = DecisionTracker(settle_samples=40)
    assert tracker.snapshot.decision is Decision.UNKNOWN
    assert tracker.snapshot.reason == 'no estimate yet'
    for k in range(3):
        assert not tracker.update(10 * k, *batch(True), [])
    assert tracker.snapshot.decision is Decision.UNKNOWN
    assert 'settling, 30 of 40' in tracker.snapshot.reason
    assert not tracker.update(30, *batch(True, valid=False), [])  # invalid ones don't count
    assert tracker.update(40, *batch(True), [])
    state = tracker.snapshot
    assert state.decision is Decision.LOW and state.reason == ''
    assert state.sequence == 49 and state.change_sequence == 49 and state.mu_level == 0.2


def test_a_restart_forgets_the_decision_and_a_change_carries_its_crossing():
    tracker = DecisionTracker(settle_samples=10)
    tracker.update(0, *batch(False), [])
    assert tracker.snapshot.decision is Decision.HIGH
    assert tracker.update(10, *batch(True), [13])
    assert tracker.snapshot.change_sequence == 13
    tracker.restart('input stream restarted: sequence went back from 20 to 0')
    state = tracker.snapshot
    assert state.decision is Decision.UNKNOWN and state.reason.startswith('input stream')
    assert state.sequence is None


def test_a_stream_that_goes_back_or_skips_has_restarted():
    health = StreamHealth(silent_after_s=0.5, restart_gap=200)
    assert health.add(0.0, 0, 10, stamp_s=0.0) == ''
    assert health.add(0.1, 10, 10, stamp_s=0.025) == ''
    assert health.add(0.2, 25, 10, stamp_s=0.07) == ''  # 5 lost: a gap, not a restart
    assert 'sequence went back' in health.add(0.3, 0, 10, stamp_s=5.0)
    assert 'time went back' in health.add(0.4, 10, 10, stamp_s=1.0)
    assert '300 samples lost' in health.add(0.5, 320, 10, stamp_s=2.0)
    report = health.report(0.5)
    assert not report.ok and 'restarted 3 time(s)' in report.message
    assert report.values['stream_restarts'] == 3


@pytest.mark.parametrize('settle', [-1])
def test_a_negative_settle_is_refused(settle):
    with pytest.raises(ValueError):
        DecisionTracker(settle)

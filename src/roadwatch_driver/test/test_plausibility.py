"""Tests of the plausibility filter: rate bound, agreement at the line and on start-up."""

import itertools
import random

import pytest

from roadwatch_driver.errors import ConfigError
from roadwatch_driver.faults import checksum_passing_flips
from roadwatch_driver.frame import FrameDecoder, Reading, encode_counts
from roadwatch_driver.plausibility import (
    PlausibilityConfig,
    PlausibilityCounters,
    PlausibilityFilter,
)
from snowplow_runtime.units import fahrenheit_to_celsius

PERIOD_S = 0.5                                     # the simulator's 2 Hz
DEGF = 5.0 / 9.0                                   # degC per degF of difference
# the node's defaults: 10 degF/min, 0.5 degF, 3 frames, the controller's 15 degF line
CONFIG = PlausibilityConfig(max_rate_c_per_s=10.0 * DEGF / 60.0, tolerance_c=0.5 * DEGF,
                            confirm_frames=3, line_c=fahrenheit_to_celsius(15.0),
                            max_gap_s=3.0)


def reading(pavement_f: float, time_s: float, air_f: float = 20.0) -> Reading:
    return Reading(fahrenheit_to_celsius(air_f), fahrenheit_to_celsius(pavement_f), time_s)


def run(gate: PlausibilityFilter, pavement_f: list[float], start_s: float = 0.0,
        air_f: float = 20.0) -> list[bool]:
    """Feed one reading per period; which were accepted."""
    return [gate.update(reading(value, start_s + i * PERIOD_S, air_f)) is not None
            for i, value in enumerate(pavement_f)]


def started(pavement_f: float = 20.0) -> PlausibilityFilter:
    """A filter that accepted three readings at `pavement_f`, the last at t = 1 s."""
    gate = PlausibilityFilter(CONFIG)
    assert run(gate, [pavement_f] * 3) == [False, False, True]
    return gate


def test_the_first_reading_waits_for_agreeing_frames() -> None:
    gate = PlausibilityFilter(CONFIG)
    assert gate.update(reading(20.0, 0.0)) is None and gate.pending == 1
    assert gate.update(reading(20.1, 0.5)) is None and gate.pending == 2
    accepted = gate.update(reading(20.0, 1.0))
    assert accepted == reading(20.0, 1.0) and gate.accepted == accepted
    assert gate.pending == 0
    assert gate.counters == PlausibilityCounters(accepted=1, confirmations=1)


def test_a_start_up_run_that_disagrees_starts_again() -> None:
    gate = PlausibilityFilter(CONFIG)
    assert run(gate, [20.0, 40.0, 20.0, 20.0, 20.0]) == [False] * 4 + [True]
    assert gate.counters.unconfirmed_start == 2
    # a run must also stay on one side of the line
    gate = PlausibilityFilter(CONFIG)
    assert run(gate, [15.1, 14.9, 15.0, 15.1, 15.0]) == [False] * 4 + [True]
    assert gate.counters.unconfirmed_start == 2


def test_readings_within_the_rate_follow_at_once() -> None:
    gate = started()
    # 0.5 degF per frame is the tolerance, plus 10 degF/min * 0.5 s = 0.083 degF
    assert run(gate, [20.5, 21.08, 21.6, 21.1], start_s=1.5) == [True] * 4
    assert gate.counters == PlausibilityCounters(accepted=5, confirmations=1)


def test_a_single_jump_is_rejected_for_its_rate() -> None:
    gate = started()
    assert run(gate, [20.0, 27.2, 20.0, 20.1], start_s=1.5) == [True, False, True, True]
    assert gate.counters.implausible_rate == 1
    assert gate.accepted.pavement_temperature_c == fahrenheit_to_celsius(20.1)


def test_the_air_temperature_is_bounded_too() -> None:
    gate = started()
    assert gate.update(reading(20.0, 1.5, air_f=45.6)) is None
    assert gate.update(reading(20.0, 2.0)) is not None
    assert gate.counters.implausible_rate == 1


def test_the_bound_grows_with_the_time_since_the_accepted_reading() -> None:
    gate = started()
    assert gate.update(reading(20.9, 1.5)) is None          # 0.9 > 0.583 degF in 0.5 s
    assert gate.update(reading(20.9, 2.5)) is None          # from 20.9: pending run of 2
    gate = started()
    assert gate.update(reading(20.9, 3.5)) is not None      # 0.9 <= 0.5 + 10 * 2.5 / 60


def test_a_real_step_is_followed_once_frames_agree() -> None:
    gate = started()                                        # a bridge deck 6 degF colder
    assert run(gate, [26.0, 26.0, 26.1, 26.0], start_s=1.5) == [False, False, True, True]
    assert gate.counters == PlausibilityCounters(accepted=3, confirmations=2)


@pytest.mark.parametrize(('before', 'after'), [(15.2, 14.9), (14.8, 15.1)])
def test_crossing_the_line_either_way_needs_agreeing_frames(before: float,
                                                            after: float) -> None:
    gate = started(before)
    assert run(gate, [after] * 3, start_s=1.5) == [False, False, True]
    assert gate.accepted.pavement_temperature_c == fahrenheit_to_celsius(after)
    assert gate.counters.confirmations == 2 and gate.counters.rejected == 0


def test_a_single_frame_across_the_line_is_never_accepted() -> None:
    gate = started(15.2)
    assert run(gate, [14.9, 15.2, 14.9, 14.9, 15.1], start_s=1.5) == [
        False, True, False, False, True]
    assert gate.counters.unconfirmed_crossing == 3
    assert gate.accepted.pavement_temperature_c >= CONFIG.line_c


def test_after_a_gap_the_next_reading_is_a_start_again() -> None:
    gate = started()
    assert gate.update(reading(20.0, 1.0 + 3.5)) is None
    assert gate.update(reading(20.0, 5.0)) is None
    assert gate.update(reading(20.0, 5.5)) is not None
    assert gate.counters.confirmations == 2


def test_several_frames_of_one_read_share_a_stamp() -> None:
    gate = started()
    assert gate.update(reading(20.4, 1.0)) is not None      # elapsed 0: the tolerance
    assert gate.update(reading(21.0, 1.0)) is None


@pytest.mark.parametrize('changes', [
    {'max_rate_c_per_s': 0.0}, {'max_rate_c_per_s': float('inf')}, {'tolerance_c': -0.1},
    {'confirm_frames': 1}, {'confirm_frames': 3.0}, {'line_c': float('nan')},
    {'max_gap_s': 0.0},
])
def test_invalid_config_is_rejected(changes: dict[str, float]) -> None:
    values = {'max_rate_c_per_s': 0.1, 'tolerance_c': 0.3, 'confirm_frames': 3,
              'line_c': -9.4, 'max_gap_s': 3.0}
    with pytest.raises(ConfigError, match=next(iter(changes))):
        PlausibilityConfig(**(values | changes))


def decode(frame: bytes, time_s: float) -> Reading | None:
    readings = FrameDecoder().feed(frame, time_s)
    return readings[0] if readings else None


@pytest.mark.parametrize(('air', 'pavement'), [(777, 896), (200, 150), (200, 152), (-40, 149),
                                               (320, 0xAB), (-5, 160)])
def test_no_checksum_passing_corruption_changes_the_side_or_moves_beyond_the_bound(
        air: int, pavement: int) -> None:
    """Each double-bit corruption the checksum passes, alone among good frames: only one
    indistinguishable from sensor noise (within the tolerance, same side) is accepted."""
    sent = encode_counts(air, pavement)
    corrupted = checksum_passing_flips(sent)
    assert corrupted
    gate = PlausibilityFilter(CONFIG)
    clock = itertools.count()
    for _ in range(3):
        gate.update(decode(sent, next(clock) * PERIOD_S))
    truth = gate.accepted
    assert truth is not None
    for frame in corrupted:
        if (bad := decode(frame, 0.0)) is None:
            continue                                        # out of range: the decoder rejects
        bad = Reading(bad.air_temperature_c, bad.pavement_temperature_c,
                      next(clock) * PERIOD_S)
        if gate.update(bad) is not None:
            assert (bad.pavement_temperature_c < CONFIG.line_c) == (
                truth.pavement_temperature_c < CONFIG.line_c)
            for got, true in ((bad.air_temperature_c, truth.air_temperature_c),
                              (bad.pavement_temperature_c, truth.pavement_temperature_c)):
                assert abs(got - true) <= CONFIG.tolerance_c + 1e-9
        assert gate.update(decode(sent, next(clock) * PERIOD_S)) is not None


def test_random_bad_frames_never_confirm_each_other() -> None:
    """Two checksum-passing corruptions in a row (of 20 degF air, 15.0 degF pavement) are
    rejected unless both lie within the noise bound of the truth."""
    rng = random.Random(7)
    sent = encode_counts(200, 150)
    corrupted = [r for f in checksum_passing_flips(sent) if (r := decode(f, 0.0)) is not None]
    gate = PlausibilityFilter(CONFIG)
    time_s = 0.0
    for _ in range(3):
        gate.update(decode(sent, time_s))
        time_s += PERIOD_S
    truth = gate.accepted
    far = 0
    for _ in range(2000):
        for bad in rng.sample(corrupted, 2):
            accepted = gate.update(Reading(bad.air_temperature_c, bad.pavement_temperature_c,
                                           time_s))
            time_s += PERIOD_S
            near = (max(abs(bad.air_temperature_c - truth.air_temperature_c),
                        abs(bad.pavement_temperature_c - truth.pavement_temperature_c))
                    <= CONFIG.tolerance_c + 1e-9
                    and bad.pavement_temperature_c >= CONFIG.line_c)
            far += not near
            assert accepted is None or near
        gate.update(decode(sent, time_s))
        time_s += PERIOD_S
    assert far > 3000

"""The external watchdog model: a retriggerable monostable gating the active-low SSR."""

import pytest

from applicator_control.errors import InvalidInputError
from applicator_control.watchdog_hardware import (
    PinSample,
    format_pin_sample,
    heartbeat_edges,
    parse_pin_log,
    spreading_intervals,
)

ON, OFF = False, True  # relay pin levels, active low


def beating(start, stop, period, relay=ON):
    """Heartbeat edges every `period` from `start` to `stop` with the relay at `relay`."""
    samples, level, t = [], False, start
    while t <= stop + 1e-9:
        level = not level
        samples.append(PinSample(round(t, 6), relay, level))
        t += period
    return samples


def test_the_spreader_stops_one_timeout_after_the_last_edge():
    samples = [PinSample(0.0, OFF, False), *beating(0.1, 1.0, 0.1)]  # ON from 0.1 s
    assert heartbeat_edges(samples)[-1] == pytest.approx(1.0)
    # the process dies at 1.05 s with the relay pin left ON
    assert spreading_intervals(samples, 0.25, end=5.0) == [(0.1, pytest.approx(1.25))]
    assert spreading_intervals(samples, None, end=5.0) == [(0.1, 5.0)]  # no watchdog: ON


def test_the_relay_pin_switches_the_spreader_while_the_heartbeat_runs():
    samples = [PinSample(0.0, OFF, False), PinSample(0.1, OFF, True),
               PinSample(0.15, ON, True), PinSample(0.2, ON, False),
               PinSample(0.3, ON, True), PinSample(0.35, OFF, True),
               PinSample(0.4, OFF, False)]
    assert spreading_intervals(samples, 0.25, end=1.0) == [(0.15, 0.35)]


def test_no_edge_no_enable_and_a_slow_heartbeat_gaps():
    assert spreading_intervals([PinSample(0.0, ON, False)], 0.25, end=2.0) == []
    samples = [PinSample(0.0, ON, False), PinSample(0.1, ON, True), PinSample(0.5, ON, False)]
    assert spreading_intervals(samples, 0.25, end=0.6) == [(0.1, 0.35), (0.5, 0.6)]


def test_active_high_wiring():
    samples = [PinSample(0.0, True, False), PinSample(0.1, True, True)]
    assert spreading_intervals(samples, 0.25, end=1.0, active_low=False) == [(0.1, 0.35)]
    assert spreading_intervals(samples, 0.25, end=1.0) == []


def test_the_pin_log_round_trips_and_rejects_bad_lines():
    samples = [PinSample(12.5, True, False), PinSample(12.6, False, True)]
    text = ''.join(format_pin_sample(sample) for sample in samples)
    assert text == '12.500000,1,0\n12.600000,0,1\n'
    assert parse_pin_log(text) == samples
    with pytest.raises(InvalidInputError, match=r"line 2 '1\.0,2,0'"):
        parse_pin_log('0.5,1,0\n1.0,2,0\n')
    with pytest.raises(InvalidInputError, match='line 1'):
        parse_pin_log('0.5;1;0\n')
    with pytest.raises(InvalidInputError, match='before the last pin sample'):
        spreading_intervals(samples, 0.25, end=12.0)

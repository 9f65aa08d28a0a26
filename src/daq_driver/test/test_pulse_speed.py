"""Speed from the vehicle speed sensor's pulse counter (pulse_speed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from daq_driver.errors import ComediUnavailable, DaqError
from daq_driver.pulse_speed import ComediPulseCounter, PulseSpeedMeter, SimPulseCounter
from daq_driver.sample_sources import SampleBlock

FS = 400.0


def block(first: int, n: int, speed_mps: float | np.ndarray) -> SampleBlock:
    zeros = np.zeros(n)
    return SampleBlock(time_s=(first + np.arange(n)) / FS, lateral_force_n=zeros,
                       lateral_accel_mps2=zeros, vertical_accel_mps2=zeros,
                       speed_mps=np.broadcast_to(speed_mps, (n,)).astype(float),
                       flags=np.zeros(n, np.uint8))


def test_a_steady_speed_comes_back_from_its_pulses():
    counter, meter = SimPulseCounter(5.0), PulseSpeedMeter(5.0, 0.25)
    speeds = [meter.add(*counter.read(block(k * 10, 10, 13.4))) for k in range(200)]
    assert math.isnan(speeds[0])  # one reading spans no time
    # a window of 0.25 s holds ~16.75 pulses: the count's whole pulses bound the error
    assert np.allclose(speeds[20:], 13.4, atol=1.0 / (5.0 * 0.25))
    assert np.mean(speeds[20:]) == pytest.approx(13.4, abs=0.02)


def test_the_counter_rolls_over_without_a_jump():
    meter = PulseSpeedMeter(1.0, 1.0, counter_bits=8)
    readings = [(250 + 10 * k) % 256 for k in range(6)]  # wraps between 250 and 4
    speeds = [meter.add(count, 0.1 * k) for k, count in enumerate(readings)]
    assert speeds[1:] == pytest.approx([100.0] * 5)


def test_a_standstill_is_zero_and_a_time_going_back_starts_over():
    meter = PulseSpeedMeter(5.0, 0.25)
    assert math.isnan(meter.add(100, 1.0))
    assert meter.add(100, 1.1) == 0.0
    assert math.isnan(meter.add(100, 0.5))
    assert meter.add(105, 0.6) == pytest.approx(10.0)


def test_the_window_follows_a_change_of_speed():
    counter, meter = SimPulseCounter(20.0), PulseSpeedMeter(20.0, 0.25)
    speeds = [meter.add(*counter.read(block(k * 10, 10, 10.0 if k < 100 else 20.0)))
              for k in range(200)]
    assert speeds[99] == pytest.approx(10.0, abs=0.2)
    assert speeds[100 + 11] == pytest.approx(20.0, abs=0.2)  # 0.25 s + a batch later


def test_a_nan_speed_counts_no_pulses():
    counter = SimPulseCounter(5.0)
    counter.read(block(0, 10, 10.0))
    before = counter.read(block(10, 10, 10.0))[0]  # 0.475 m: 2 pulses
    after = [counter.read(block(20 + 10 * k, 10, np.nan))[0] for k in range(10)]
    assert before == 2 and after == [2] * 10  # + 0.0125 m: the half step into NaN


@pytest.mark.parametrize(('args', 'message'), [
    ((0.0, 0.25), 'pulses_per_m'), ((5.0, 0.0), 'window'), ((math.nan, 0.25), 'pulses_per_m')])
def test_bad_settings_are_refused(args, message):
    with pytest.raises(DaqError, match=message):
        PulseSpeedMeter(*args)


def test_without_a_comedi_device_the_counter_says_so(tmp_path):
    with pytest.raises(ComediUnavailable, match='does not exist'):
        ComediPulseCounter(str(tmp_path / 'comedi0'), 5, 0)

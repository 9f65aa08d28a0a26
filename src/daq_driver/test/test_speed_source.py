"""Speed source selection: external speed within its max age, else NaN and flagged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from daq_driver.analog_front_end import CHANNELS, AnalogFrontEnd
from daq_driver.calibration import AdcRange, ChannelCalibration
from daq_driver.errors import DaqError
from daq_driver.sample_flags import SampleFlag
from daq_driver.speed_source import SpeedSelector

ANALOG = np.array([13.0, 13.1, 13.2])
FLAGS = np.array([0, SampleFlag.SATURATED, 0], np.uint8)


def test_analog_keeps_the_channel() -> None:
    speed, flags, stamp = SpeedSelector('analog', 1.0).stamp(ANALOG, FLAGS, 5.0)
    assert speed is ANALOG and flags is FLAGS and stamp.source == 'analog' and not stamp.stale


def test_external_speed_within_its_age_then_stale() -> None:
    selector = SpeedSelector('bus', 0.3)
    speed, flags, stamp = selector.stamp(ANALOG, FLAGS, 1.0)          # nothing received
    assert np.isnan(speed).all() and stamp.stale and math.isinf(stamp.age_s)
    assert (flags & SampleFlag.SPEED_STALE).all()
    assert (flags & ~np.uint8(SampleFlag.SPEED_STALE)).tolist() == FLAGS.tolist()
    selector.update(8.5, 10.0)
    speed, flags, stamp = selector.stamp(ANALOG, FLAGS, 10.25)
    assert speed.tolist() == [8.5] * 3 and flags.tolist() == FLAGS.tolist()
    assert stamp.age_s == pytest.approx(0.25) and stamp.speed_mps == 8.5
    speed, flags, stamp = selector.stamp(ANALOG, FLAGS, 10.35)
    assert np.isnan(speed).all() and stamp.stale and (flags & SampleFlag.SPEED_STALE).all()
    assert selector.stale_samples == 6


@pytest.mark.parametrize('bad', [math.nan, -1.0, math.inf])
def test_an_unavailable_speed_is_missing(bad: float) -> None:
    selector = SpeedSelector('gnss', 1.5)
    selector.update(bad, 1.0)
    speed, _, stamp = selector.stamp(ANALOG, FLAGS, 1.0)
    assert np.isnan(speed).all() and stamp.stale


def test_bad_settings() -> None:
    with pytest.raises(DaqError, match='unknown speed source'):
        SpeedSelector('radar', 1.0)
    with pytest.raises(DaqError, match='max age'):
        SpeedSelector('bus', 0.0)


def test_an_external_speed_leaves_the_analog_speed_channel_unflagged() -> None:
    calibrations = [ChannelCalibration(name, 1.0, 0.0) for name in CHANNELS]
    adc = AdcRange()
    codes = np.full((2, 4), adc.maxdata // 2)
    codes[0, 3] = adc.maxdata               # an unconnected speed input at the rail
    codes[1, 0] = 0                         # the load cell at the rail
    analog = AnalogFrontEnd(calibrations, adc).convert(codes).flags
    external = AnalogFrontEnd(calibrations, adc, frozenset({'speed'}))
    assert analog.tolist() == [SampleFlag.SATURATED, SampleFlag.SATURATED]
    assert external.convert(codes).flags.tolist() == [0, SampleFlag.SATURATED]
    assert external.with_offsets({'lateral_force': 0.1}).unflagged == {'speed'}

"""The analog path of the friction wheel: sensor volts through a 16-bit ADC to SI units.

The Sensoray 626 digitises the load cell, the two accelerometer axes and a speed signal
at 400 Hz with 16 bits (report §2.1). `AnalogFrontEnd` turns raw ADC codes into SI with
each channel's calibration (`si = gain * (volts - offset_v)`) and flags codes at the ADC
rails as saturated. The simulator goes through the same path in reverse
(`SimulatedAdc`), so calibration, quantisation, saturation and the zero-offset routine
behave in simulation as they do on the truck.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from daq_driver.calibration import AdcRange, ChannelCalibration
from daq_driver.errors import CalibrationError
from daq_driver.sample_flags import SampleFlag

CHANNELS = ('lateral_force', 'lateral_accel', 'vertical_accel', 'speed')
"""ADC channels in scan order; SI units N, m/s², m/s², m/s."""

ZEROED_CHANNELS = ('lateral_force', 'lateral_accel', 'vertical_accel')
"""Channels the zero-offset routine zeroes (the wheel lifted, the truck at rest)."""


@dataclass(frozen=True)
class ConvertedScans:
    """One block of scans in SI, with the volts they came from and per-sample flags."""

    si: np.ndarray        # (n, 4) in CHANNELS order
    volts: np.ndarray     # (n, 4)
    flags: np.ndarray     # (n,) uint8 FLAG_SATURATED / FLAG_NON_FINITE


class AnalogFrontEnd:
    """Raw ADC codes of the four channels -> SI values and quality flags; the channels in
    `unflagged` (the speed, when it comes from elsewhere) never flag a sample."""

    def __init__(self, calibrations: Sequence[ChannelCalibration], adc: AdcRange,
                 unflagged: frozenset[str] = frozenset()) -> None:
        if tuple(c.name for c in calibrations) != CHANNELS:
            raise CalibrationError(f'calibrations must be for {CHANNELS} in that order')
        if any(not np.isfinite(c.gain) or c.gain == 0.0 for c in calibrations):
            raise CalibrationError('every channel gain must be finite and non-zero')
        self.calibrations = tuple(calibrations)
        self.adc = adc
        self.unflagged = frozenset(unflagged)
        self._flagged = [j for j, name in enumerate(CHANNELS) if name not in self.unflagged]

    def convert(self, codes: np.ndarray) -> ConvertedScans:
        """Codes of shape (n, 4) -> SI; a code at either rail flags that sample."""
        codes = np.asarray(codes)
        volts = self.adc.codes_to_volts(codes)
        si = np.column_stack([c.to_si(volts[:, j]) for j, c in enumerate(self.calibrations)])
        flags = np.zeros(len(codes), np.uint8)
        saturated = self.adc.saturated_codes(codes)[:, self._flagged].any(axis=1)
        flags[saturated] |= np.uint8(SampleFlag.SATURATED)
        flags[~np.isfinite(si[:, self._flagged]).all(axis=1)] |= np.uint8(SampleFlag.NON_FINITE)
        return ConvertedScans(si, volts, flags)

    def with_offsets(self, offsets_v: dict[str, float]) -> AnalogFrontEnd:
        """The same front end with new zero offsets for the named channels."""
        calibrations = [
            ChannelCalibration(c.name, c.gain, offsets_v.get(c.name, c.offset_v))
            for c in self.calibrations
        ]
        return AnalogFrontEnd(calibrations, self.adc, self.unflagged)


class SimulatedAdc:
    """The sensors and the ADC in reverse: SI values -> volts -> 16-bit codes.

    `sensor_offsets_v` is the sensors' true zero error, which the zero-offset routine of
    the node has to find; the rails clip like the real converter does.
    """

    def __init__(self, calibrations: Sequence[ChannelCalibration], adc: AdcRange,
                 sensor_offsets_v: Sequence[float] = (0.0, 0.0, 0.0, 0.0)) -> None:
        self._gains = np.array([c.gain for c in calibrations], float)
        self._offsets = np.asarray(sensor_offsets_v, float)
        self.adc = adc

    def codes(self, si: np.ndarray) -> np.ndarray:
        """(n, 4) SI values -> the codes the ADC would read."""
        volts = np.asarray(si, float) / self._gains + self._offsets
        span = self.adc.v_max - self.adc.v_min
        codes = np.rint((volts - self.adc.v_min) / span * self.adc.maxdata)
        return np.clip(codes, 0, self.adc.maxdata).astype(np.int64)

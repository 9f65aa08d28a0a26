"""ADC code -> volts -> SI conversion, zero-offset estimation and saturation detection.

The report's DAQ is a Sensoray 626 (§2.1): 16-bit conversion over +-10 V. Per channel the
calibration is linear, ``si = gain * (volts - offset_v)``; the zero offset is re-estimated
from a block recorded at rest (e.g. truck stopped, wheel lifted).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from daq_driver.errors import CalibrationError


@dataclass(frozen=True)
class AdcRange:
    """A converter range as comedi describes it: codes 0..maxdata span v_min..v_max."""

    v_min: float = -10.0
    v_max: float = 10.0
    maxdata: int = 2**16 - 1

    def codes_to_volts(self, codes: np.ndarray) -> np.ndarray:
        """Linear code -> volt mapping (comedi_to_phys without the out-of-range NaN)."""
        return self.v_min + (self.v_max - self.v_min) * np.asarray(codes, float) / self.maxdata

    def saturated_codes(self, codes: np.ndarray, margin_codes: int = 2) -> np.ndarray:
        """True where a raw code is within ``margin_codes`` of 0 or ``maxdata`` (clipped)."""
        codes = np.asarray(codes)
        return (codes <= margin_codes) | (codes >= self.maxdata - margin_codes)

    def saturated_volts(self, volts: np.ndarray, margin_fraction: float = 1e-3) -> np.ndarray:
        """True where a voltage is within ``margin_fraction`` of the span from a rail.
        Non-finite volts are not called saturated (they are flagged NON_FINITE)."""
        volts = np.asarray(volts, float)
        margin = margin_fraction * (self.v_max - self.v_min)
        with np.errstate(invalid="ignore"):
            return (volts <= self.v_min + margin) | (volts >= self.v_max - margin)


@dataclass(frozen=True)
class ChannelCalibration:
    """Linear sensor calibration: ``si = gain * (volts - offset_v)``."""

    name: str
    gain: float
    offset_v: float = 0.0

    def to_si(self, volts: np.ndarray) -> np.ndarray:
        return self.gain * (np.asarray(volts, float) - self.offset_v)

    def si_limits(self, adc: AdcRange) -> tuple[float, float]:
        """Physical values at the converter rails (ordered low, high); use as the
        saturation limits of the channel in SI."""
        ends = (float(self.to_si(adc.v_min)), float(self.to_si(adc.v_max)))
        return min(ends), max(ends)


def apply_calibration(volts: np.ndarray, channels: Sequence[ChannelCalibration]) -> np.ndarray:
    """Convert an (n_samples, n_channels) block of volts to SI, column by column.
    NaN stays NaN."""
    volts = np.asarray(volts, float)
    if volts.ndim != 2 or volts.shape[1] != len(channels):
        raise CalibrationError(
            f"expected (n, {len(channels)}) volts for {[c.name for c in channels]}, "
            f"got shape {volts.shape}"
        )
    return np.column_stack([c.to_si(volts[:, j]) for j, c in enumerate(channels)])


def estimate_zero_offsets(
    volts: np.ndarray,
    channels: Sequence[ChannelCalibration],
    expected_si: Sequence[float] | None = None,
    min_samples: int = 100,
) -> tuple[float, ...]:
    """New ``offset_v`` per channel from a block recorded at rest, so that the block's mean
    reads ``expected_si`` (default 0). Non-finite samples are ignored; fewer than
    ``min_samples`` finite samples in a channel is an error."""
    volts = np.asarray(volts, float)
    if volts.ndim != 2 or volts.shape[1] != len(channels):
        raise CalibrationError(f"expected (n, {len(channels)}) volts, got shape {volts.shape}")
    expected = np.zeros(len(channels)) if expected_si is None else np.asarray(expected_si, float)
    if expected.shape != (len(channels),):
        raise CalibrationError(f"expected_si needs {len(channels)} values")
    offsets = []
    for j, channel in enumerate(channels):
        column = volts[:, j]
        finite = column[np.isfinite(column)]
        if len(finite) < min_samples:
            raise CalibrationError(
                f"{channel.name}: {len(finite)} finite samples, need {min_samples} for a zero"
            )
        offsets.append(float(finite.mean() - expected[j] / channel.gain))
    return tuple(offsets)


def with_offsets(
    channels: Sequence[ChannelCalibration], offsets_v: Sequence[float]
) -> tuple[ChannelCalibration, ...]:
    """The same calibrations with new zero offsets (from :func:`estimate_zero_offsets`)."""
    if len(offsets_v) != len(channels):
        raise CalibrationError(f"{len(offsets_v)} offsets for {len(channels)} channels")
    return tuple(replace(c, offset_v=float(o)) for c, o in zip(channels, offsets_v, strict=True))

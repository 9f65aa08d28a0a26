"""Vehicle speed from a pulse counter: the truck's vehicle-speed-sensor (VSS) signal.

A VSS gives a fixed number of pulses per metre (the truck's calibration, pulses per mile
/ 1609.344). `PulseSpeedMeter` turns counter readings into a speed over a sliding window,
unwrapping the counter's roll-over; `SimPulseCounter` counts the pulses of a simulated
drive's own speed; `ComediPulseCounter` reads a counter channel of the Sensoray 626 (or
any comedi board) with `comedi_data_read`. A reading that fails gives no speed, and the
speed selector then marks the samples stale.
"""

from __future__ import annotations

from collections import deque
import math
import time

import numpy as np

from daq_driver.errors import DaqError
from daq_driver.sample_sources import SampleBlock

COUNTER_BITS = 24
"""Width of the Sensoray 626's counters."""


def _check_pulses_per_m(pulses_per_m: float) -> None:
    if not (math.isfinite(pulses_per_m) and pulses_per_m > 0.0):
        raise DaqError(f'pulses_per_m must be a finite number > 0, got {pulses_per_m}')


class PulseSpeedMeter:
    """Speed (m/s) from counter readings: pulses counted over the last `window_s`."""

    def __init__(self, pulses_per_m: float, window_s: float,
                 counter_bits: int = COUNTER_BITS) -> None:
        _check_pulses_per_m(pulses_per_m)
        if not (math.isfinite(window_s) and window_s > 0.0):
            raise DaqError(f'pulse window must be a finite number of s > 0, got {window_s}')
        self.pulses_per_m = pulses_per_m
        self.window_s = window_s
        self._modulus = 1 << counter_bits
        self._readings: deque[tuple[float, int]] = deque()  # (time, unwrapped count)
        self._last_count = 0

    def add(self, count: int, time_s: float) -> float:
        """A counter reading at `time_s`; returns the speed over the window ending now
        (NaN until two readings span some time; a time going back starts over)."""
        if self._readings and time_s <= self._readings[-1][0]:
            self._readings.clear()
        if not self._readings:
            self._readings.append((time_s, 0))
            self._last_count = count
            return math.nan
        total = self._readings[-1][1] + (count - self._last_count) % self._modulus
        self._last_count = count
        self._readings.append((time_s, total))
        while len(self._readings) > 2 and self._readings[1][0] <= time_s - self.window_s:
            self._readings.popleft()
        start_s, start_total = self._readings[0]
        return (total - start_total) / (time_s - start_s) / self.pulses_per_m


class SimPulseCounter:
    """The counter of a simulated VSS: pulses of the distance the samples' speed covers."""

    def __init__(self, pulses_per_m: float, counter_bits: int = COUNTER_BITS) -> None:
        _check_pulses_per_m(pulses_per_m)
        self._pulses_per_m = pulses_per_m
        self._modulus = 1 << counter_bits
        self._distance_m = 0.0
        self._last: tuple[float, float] | None = None  # (time, speed) of the last sample

    def read(self, block: SampleBlock) -> tuple[int, float]:
        """(count, data time) at the end of `block`, whose speeds the truck drove."""
        t = np.asarray(block.time_s, float)
        v = np.nan_to_num(np.asarray(block.speed_mps, float), nan=0.0, posinf=0.0)
        v = np.maximum(v, 0.0)
        if self._last is not None:
            t, v = np.r_[self._last[0], t], np.r_[self._last[1], v]
        self._distance_m += float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))
        self._last = (float(t[-1]), float(v[-1]))
        return int(self._distance_m * self._pulses_per_m) % self._modulus, float(t[-1])

    def close(self) -> None:
        """Nothing to release."""


class ComediPulseCounter:
    """A counter channel of a comedi board counting the VSS pulses, read per batch."""

    def __init__(self, device_path: str, subdevice: int, channel: int) -> None:
        from daq_driver.comedi_binding import ComediDevice  # libcomedi is loaded here

        self._device = ComediDevice(device_path)
        self._subdevice, self._channel = subdevice, channel

    def read(self, _block: SampleBlock) -> tuple[int, float]:
        """(count, monotonic time) now; ComediError when the read fails."""
        return self._device.data_read(self._subdevice, self._channel, 0), time.monotonic()

    def close(self) -> None:
        self._device.close()

"""Which speed each friction-wheel sample carries: the analog channel, the bus, GNSS or
the vehicle-speed-sensor pulse counter.

With `analog` the samples keep the DAQ's speed channel. With `bus` (vehicle/twist),
`gnss` (gnss/vel) or `pulse` (`pulse_speed`) the newest speed is used while it is no
older than the source's `max_age_s`; a stale, missing or non-finite speed gives NaN with
FLAG_SPEED_STALE, so the estimate downstream is invalid for those samples (the pipeline
takes only finite speeds), never a guess. Times are one monotonic clock, in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from daq_driver.errors import DaqError
from daq_driver.sample_flags import SampleFlag

SPEED_SOURCES = ('analog', 'bus', 'gnss', 'pulse')


@dataclass(frozen=True)
class SpeedStamp:
    """The speed given to one batch: its source and age (inf: none received yet)."""

    source: str
    speed_mps: float
    age_s: float
    stale: bool


class SpeedSelector:
    """Holds the newest external speed and stamps batches with it."""

    def __init__(self, source: str, max_age_s: float) -> None:
        if source not in SPEED_SOURCES:
            raise DaqError(f'unknown speed source {source!r}; use one of {SPEED_SOURCES}')
        if not (math.isfinite(max_age_s) and max_age_s > 0.0):
            raise DaqError(f'speed max age must be a finite number > 0, got {max_age_s}')
        self.source = source
        self.max_age_s = max_age_s
        self._speed = math.nan
        self._time_s = -math.inf
        self.stale_samples = 0

    def update(self, speed_mps: float, receive_time_s: float) -> None:
        """A speed message arrived (NaN: its source marked the speed unavailable)."""
        self._speed = speed_mps if math.isfinite(speed_mps) and speed_mps >= 0.0 else math.nan
        self._time_s = receive_time_s

    def stamp(self, analog_mps: np.ndarray, flags: np.ndarray, now_s: float
              ) -> tuple[np.ndarray, np.ndarray, SpeedStamp]:
        """(speeds, flags, stamp) of a batch whose analog speeds and flags are given."""
        if self.source == 'analog':
            return analog_mps, flags, SpeedStamp('analog', math.nan, 0.0, False)
        age = max(0.0, now_s - self._time_s)
        stale = not math.isfinite(self._speed) or age > self.max_age_s
        n = len(analog_mps)
        if stale:
            self.stale_samples += n
            return (np.full(n, math.nan), flags | np.uint8(SampleFlag.SPEED_STALE),
                    SpeedStamp(self.source, math.nan, age, True))
        return np.full(n, self._speed), flags, SpeedStamp(self.source, self._speed, age, False)

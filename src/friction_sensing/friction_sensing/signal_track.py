"""A curvature source's samples received with their stamps, sampled at the friction
wheel's sample times.

The steering compensation (report §2.2) takes the lateral demand from a yaw rate
[rad/s] or a steering wheel angle [rad] where one is fresh. Each sample time gets the
latest value stamped at or before it (a causal zero-order hold) if that one is at most
``max_age_s`` older and finite; otherwise the sample has none (the accelerometer is used).
A stamp that goes back restarts the track (a replayed or restarted source).
"""

from typing import NamedTuple

import numpy as np

from friction_sensing.validation import require_positive


class TrackSamples(NamedTuple):
    """The signal per sample time and where it is fresh."""

    value: np.ndarray
    """The signal's unit; NaN where not ``fresh``."""
    fresh: np.ndarray
    """bool: a finite value at most max_age_s old."""


class SignalTrack:
    """The values of the last ``horizon_s`` (module docstring)."""

    def __init__(self, max_age_s: float, horizon_s: float = 5.0) -> None:
        self.max_age_s = require_positive('max_age_s', max_age_s)
        self._horizon_s = max(require_positive('horizon_s', horizon_s), max_age_s)
        self._stamps = np.empty(0)
        self._values = np.empty(0)
        self.restarts = 0

    @property
    def newest_stamp_s(self) -> float | None:
        """Stamp [s] of the latest value received, None before the first."""
        return float(self._stamps[-1]) if self._stamps.size else None

    def add(self, stamp_s: float, value: float) -> None:
        """One value (NaN: the source said it is not usable) stamped `stamp_s`."""
        if self._stamps.size and stamp_s < self._stamps[-1]:
            self._stamps, self._values = np.empty(0), np.empty(0)
            self.restarts += 1
        keep = self._stamps >= stamp_s - self._horizon_s
        self._stamps = np.append(self._stamps[keep], stamp_s)
        self._values = np.append(self._values[keep], value)

    def sample(self, times_s: np.ndarray) -> TrackSamples:
        """The value at each of `times_s` [s, the stamps' clock]."""
        times = np.asarray(times_s, dtype=np.float64)
        latest = np.searchsorted(self._stamps, times, side='right') - 1
        known = latest >= 0
        index = np.maximum(latest, 0)
        if not self._stamps.size:
            return TrackSamples(np.full(times.shape, np.nan), np.zeros(times.shape, bool))
        value = self._values[index]
        fresh = known & (times - self._stamps[index] <= self.max_age_s) & np.isfinite(value)
        return TrackSamples(np.where(fresh, value, np.nan), fresh)

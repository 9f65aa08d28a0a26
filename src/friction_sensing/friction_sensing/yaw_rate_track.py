"""Yaw rates received with their stamps, sampled at the friction wheel's sample times.

The steering compensation (report §2.2) takes the lateral demand r * v from a yaw rate r
[rad/s, REP-103: about z up, positive left] where one is fresh. Each sample time gets the
latest yaw rate stamped at or before it (a causal zero-order hold) if that one is at most
``max_age_s`` older and finite; otherwise the sample has none (the accelerometer is used).
A stamp that goes back restarts the track (a replayed or restarted source).
"""

from typing import NamedTuple

import numpy as np

from friction_sensing.validation import require_positive


class YawRateSamples(NamedTuple):
    """Yaw rate per sample time and where it is fresh."""

    yaw_rate_radps: np.ndarray
    """rad/s; NaN where not ``fresh``."""
    fresh: np.ndarray
    """bool: a finite yaw rate at most max_age_s old."""


class YawRateTrack:
    """The yaw rates of the last ``horizon_s`` (module docstring)."""

    def __init__(self, max_age_s: float, horizon_s: float = 5.0) -> None:
        self.max_age_s = require_positive('yaw_rate_max_age_s', max_age_s)
        self._horizon_s = max(require_positive('horizon_s', horizon_s), max_age_s)
        self._stamps = np.empty(0)
        self._values = np.empty(0)
        self.restarts = 0

    @property
    def newest_stamp_s(self) -> float | None:
        """Stamp [s] of the latest yaw rate received, None before the first."""
        return float(self._stamps[-1]) if self._stamps.size else None

    def add(self, stamp_s: float, yaw_rate_radps: float) -> None:
        """One yaw rate (NaN: the source said it is not usable) stamped `stamp_s`."""
        if self._stamps.size and stamp_s < self._stamps[-1]:
            self._stamps, self._values = np.empty(0), np.empty(0)
            self.restarts += 1
        keep = self._stamps >= stamp_s - self._horizon_s
        self._stamps = np.append(self._stamps[keep], stamp_s)
        self._values = np.append(self._values[keep], yaw_rate_radps)

    def sample(self, times_s: np.ndarray) -> YawRateSamples:
        """The yaw rate at each of `times_s` [s, the stamps' clock]."""
        times = np.asarray(times_s, dtype=np.float64)
        latest = np.searchsorted(self._stamps, times, side='right') - 1
        known = latest >= 0
        index = np.maximum(latest, 0)
        if not self._stamps.size:
            return YawRateSamples(np.full(times.shape, np.nan), np.zeros(times.shape, bool))
        value = self._values[index]
        fresh = known & (times - self._stamps[index] <= self.max_age_s) & np.isfinite(value)
        return YawRateSamples(np.where(fresh, value, np.nan), fresh)

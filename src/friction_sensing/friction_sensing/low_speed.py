"""Distance-scheduled smoothing of mu at low speed.

At low speed a manoeuvre of a given lateral acceleration changes the wheel's slip angle
as a_y / v^2 (section 2.2): at 10 mph a lane change saturates it and swings the force by
tens of per cent for seconds, which no linear compensation undoes. The decision targets
are set for 20-50 mph (Table 1.1: the time available is L / v), so below
``below_speed_mps`` the estimate is averaged over road *distance* instead: an
exponentially weighted mean with time constant ``distance_m / v`` (speed taken at the start
of each absolute block of ``BLOCK`` samples, so any batch split gives the same output).
Above that speed mu passes through unchanged. ``distance_m = 0`` disables it.
"""

from dataclasses import dataclass

import numpy as np

from friction_sensing.linear_filters import BlockScheduledSum
from friction_sensing.sample_quality import as_batch, good_samples
from friction_sensing.validation import require_non_negative, require_positive

BLOCK = 40
"""Samples per coefficient update (0.1 s at 400 Hz)."""


@dataclass(frozen=True)
class LowSpeedSmoothingConfig:
    """Distance over which mu is averaged below ``below_speed_mps``."""

    distance_m: float = 22.0
    below_speed_mps: float = 6.0
    min_speed_mps: float = 2.0

    def __post_init__(self) -> None:
        require_non_negative('low_speed_smoothing.distance_m', self.distance_m)
        require_positive('low_speed_smoothing.below_speed_mps', self.below_speed_mps)
        require_positive('low_speed_smoothing.min_speed_mps', self.min_speed_mps)


class LowSpeedSmoother:
    """Streaming distance-scheduled exponential mean of mu (bad samples get zero weight)."""

    def __init__(self, config: LowSpeedSmoothingConfig, sample_rate_hz: float) -> None:
        self._config = config
        self._fs = sample_rate_hz
        self._sums = BlockScheduledSum(BLOCK, 2)

    def process(self, mu: np.ndarray, speed_mps: np.ndarray, good: np.ndarray) -> np.ndarray:
        """Smoothed mu; equals mu where the speed is at or above ``below_speed_mps``."""
        cfg = self._config
        mu = as_batch('mu', mu)
        n = mu.shape[0]
        if cfg.distance_m <= 0.0:
            return mu.copy()
        speed = np.nan_to_num(as_batch('speed_mps', speed_mps, n), nan=cfg.min_speed_mps)
        ok = good_samples(mu, good)
        channels = np.stack((ok.astype(np.float64), np.where(ok, mu, 0.0)))
        sums = self._sums.process(channels, self._factors(speed[self._sums.block_starts(n)]))
        # Where the factor is 0 the sums are the inputs themselves and the mean is mu.
        have = sums[0] > 0.0
        return np.where(have, sums[1] / np.where(have, sums[0], 1.0), mu)

    def _factors(self, speed_mps: np.ndarray) -> np.ndarray:
        """Forgetting factor ``exp(-v / (distance fs))`` of each block (0 at speed)."""
        cfg = self._config
        v = np.maximum(speed_mps, cfg.min_speed_mps)
        return np.where(
            v < cfg.below_speed_mps, np.exp(-v / (cfg.distance_m * self._fs)), 0.0
        )

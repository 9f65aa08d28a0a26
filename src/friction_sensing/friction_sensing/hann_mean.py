"""Hann-weighted moving mean and variance (report section 1.4.2, last paragraph).

Weighted statistics over the last m samples with weights w_k (Hann by default, see
``sliding_sums.hann_weights``) and validity v_i in {0, 1}:
mean = sum w v x / sum w v, variance = sum w v (x - mean)^2 / sum w v.
Bad samples get zero weight (they are skipped); when the window holds no good sample
the last mean and variance are held (0 before the first good sample).
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.validation import require_positive, seconds_to_samples


class WindowStats(NamedTuple):
    """Per-sample window statistics."""

    mean: np.ndarray
    variance: np.ndarray
    coverage: np.ndarray
    """Share of the window weight carried by good samples, in [0, 1]."""
    count: np.ndarray
    """Number of good samples in the window."""


class MovingStats:
    """Streaming weighted moving mean and variance over ``window`` samples.

    Values are centred on the first good sample before they are accumulated, which keeps
    the variance accurate for signals with a large mean.
    """

    def __init__(self, window: int, kernel: str = 'hann') -> None:
        self._sums = SlidingWindowSum(window, 3, kernel)
        self._counts = SlidingWindowSum(window, 1, 'rect') if kernel != 'rect' else None
        self._centre: float | None = None
        self._mean_hold = LastGoodHold()
        self._variance_hold = LastGoodHold()

    def process(self, x: np.ndarray, good: np.ndarray | None = None) -> WindowStats:
        """Statistics of the window ending at each sample of the batch."""
        x = as_batch('x', x)
        ok = good_samples(x, good)
        if self._centre is None and ok.any():
            self._centre = float(x[np.argmax(ok)])
        centre = 0.0 if self._centre is None else self._centre
        d = np.where(ok, x - centre, 0.0)
        v = ok.astype(np.float64)
        sums = self._sums.process(np.stack((v, d, d * d)))
        count = sums[0] if self._counts is None else self._counts.process(v[None, :])[0]
        count = np.rint(count)
        weight = np.maximum(sums[0], 0.0)
        has = (count > 0.5) & (weight > 0.0)
        safe = np.where(has, weight, 1.0)
        mean_c = sums[1] / safe
        variance = np.maximum(sums[2] / safe - mean_c * mean_c, 0.0)
        mean = self._mean_hold.process(mean_c + centre, has)
        variance = self._variance_hold.process(variance, has)
        coverage = np.clip(np.where(has, weight, 0.0) / self._sums.weight_total, 0.0, 1.0)
        return WindowStats(mean, variance, coverage, count)


@dataclass(frozen=True)
class HannMeanConfig:
    """Window of the Hann-weighted arithmetic mean filter."""

    window_s: float = 0.25

    def __post_init__(self) -> None:
        require_positive('hann_mean.window_s', self.window_s)


class HannMovingMean:
    """Arithmetic moving mean with a Hann weighting window (section 1.4.2)."""

    def __init__(self, config: HannMeanConfig, sample_rate_hz: float) -> None:
        window = seconds_to_samples('hann_mean.window_s', config.window_s, sample_rate_hz)
        self._stats = MovingStats(window)

    def process(self, x: np.ndarray, good: np.ndarray | None = None) -> np.ndarray:
        """Hann-weighted mean of the window ending at each sample."""
        return self._stats.process(x, good).mean

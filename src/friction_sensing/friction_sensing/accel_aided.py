"""Accelerometer aided filter (report section 1.4.3, eq. 1.8-1.10).

1. Force and vertical acceleration are smoothed with Hann-weighted moving means.
2. For every candidate shift p in P (eq. 1.8, time steps; positive p delays the
   accelerometer) the correlation coefficient C(p) = s_yf(p) / sqrt(s_yy s_ff) (eq. 1.9)
   between the smoothed force and the shifted smoothed acceleration is computed over a
   rectangular sliding window from running co-moments. The shift with the largest
   |C(p)| is used (eq. 1.10; the report maximises C, but force and vertical acceleration
   are inversely correlated, Figure 1.8, so the magnitude is what identifies the delay).
3. The shifted acceleration, minus its long-run mean (exponential, time constant
   ``accel_mean_time_constant_s``; removes gravity and sensor offset but keeps the slow
   vibrations), is added to the smoothed force with the scale
   beta = -s_yf / (s_yy + min_accel_var): the regression coefficient that minimises the
   variance of the sum over the window. It adapts every sample and falls to 0 when the
   acceleration does not vary.
4. A secondary Hann-weighted mean removes the remaining higher frequencies.

Negative shifts need future acceleration samples, so the output is delayed by
D = max(0, -min P) samples. Bad samples get zero weight in the smoothing means, which
hold their last value through longer gaps.
"""

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from friction_sensing.delay_line import DelayLine
from friction_sensing.errors import ConfigError
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.hann_mean import MovingStats
from friction_sensing.sample_quality import as_batch
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.validation import (
    require_int,
    require_non_negative,
    require_positive,
    seconds_to_samples,
)


@dataclass(frozen=True)
class AccelAidedConfig:
    """Parameters of the accelerometer aided filter; durations in s."""

    smoothing_window_s: float = 0.025
    delays_samples: tuple[int, ...] = field(default=(-3, -2, -1, 0, 1, 2, 3))
    correlation_window_s: float = 0.5
    secondary_window_s: float = 0.25
    min_accel_var_m2ps4: float = 1.0e-6
    accel_mean_time_constant_s: float = 10.0

    def __post_init__(self) -> None:
        require_positive('accel_aided.smoothing_window_s', self.smoothing_window_s)
        require_positive('accel_aided.correlation_window_s', self.correlation_window_s)
        require_positive('accel_aided.secondary_window_s', self.secondary_window_s)
        require_non_negative('accel_aided.min_accel_var_m2ps4', self.min_accel_var_m2ps4)
        require_positive('accel_aided.accel_mean_time_constant_s', self.accel_mean_time_constant_s)
        delays = tuple(self.delays_samples)
        if not delays:
            raise ConfigError('accel_aided.delays_samples must not be empty')
        for delay in delays:
            require_int('accel_aided.delays_samples[]', delay)
        if len(set(delays)) != len(delays):
            raise ConfigError(f'accel_aided.delays_samples has duplicates: {delays}')
        object.__setattr__(self, 'delays_samples', tuple(sorted(delays)))


class AccelAidedOutput(NamedTuple):
    """Per-sample output of the accelerometer aided filter."""

    force_n: np.ndarray
    delay_samples: np.ndarray
    """Selected shift p (eq. 1.10) of the acceleration."""
    scale: np.ndarray
    """Scale beta [N/(m/s^2)] applied to the shifted acceleration."""
    correlation: np.ndarray
    """Correlation coefficient C at the selected shift."""


class AccelAidedFilter:
    """Streaming accelerometer aided filter (section 1.4.3)."""

    def __init__(self, config: AccelAidedConfig, sample_rate_hz: float) -> None:
        smoothing = seconds_to_samples(
            'accel_aided.smoothing_window_s', config.smoothing_window_s, sample_rate_hz
        )
        window = seconds_to_samples(
            'accel_aided.correlation_window_s', config.correlation_window_s, sample_rate_hz, 2
        )
        secondary = seconds_to_samples(
            'accel_aided.secondary_window_s', config.secondary_window_s, sample_rate_hz
        )
        self._shifts = np.array(config.delays_samples)
        self.output_delay = max(0, -int(self._shifts[0]))
        self._accel_taps = tuple(int(p) + self.output_delay for p in self._shifts)
        self._min_var = config.min_accel_var_m2ps4
        self._force_mean = MovingStats(smoothing)
        self._accel_mean = MovingStats(smoothing)
        self._force_delay = DelayLine(self.output_delay, fill_with_first=True)
        self._accel_delay = DelayLine(max(self._accel_taps), fill_with_first=True)
        self._moments = SlidingWindowSum(window, 3 + 3 * len(self._shifts), 'rect')
        self._secondary = MovingStats(secondary)
        self._accel_level = ExponentialSum(
            forgetting_factor(config.accel_mean_time_constant_s, sample_rate_hz), 2
        )
        self._centre: tuple[float, float] | None = None

    def process(
        self,
        force: np.ndarray,
        vertical_accel: np.ndarray,
        force_good: np.ndarray | None = None,
        accel_good: np.ndarray | None = None,
    ) -> AccelAidedOutput:
        """Filter one batch of lateral force [N] with vertical acceleration [m/s^2]."""
        force = as_batch('force', force)
        vertical_accel = as_batch('vertical_accel', vertical_accel, force.shape[0])
        n = force.shape[0]
        if n == 0:
            empty = np.zeros(0)
            return AccelAidedOutput(empty, np.zeros(0, dtype=int), empty, empty)
        f_smooth = self._force_mean.process(force, force_good).mean
        y_smooth = self._accel_mean.process(vertical_accel, accel_good).mean
        if self._centre is None:
            self._centre = (float(f_smooth[0]), float(y_smooth[0]))
        f = self._force_delay.process(f_smooth, (self.output_delay,))[0] - self._centre[0]
        y = self._accel_delay.process(y_smooth, self._accel_taps) - self._centre[1]
        channels = np.concatenate(
            (np.stack((np.ones(n), f, f * f)), y, y * y, f[None, :] * y), axis=0
        )
        sums = self._moments.process(channels)
        count = np.rint(sums[0])
        k = len(self._shifts)
        f_mean = sums[1] / count
        f_var = np.maximum(sums[2] / count - f_mean * f_mean, 0.0)
        y_mean = sums[3 : 3 + k] / count
        y_var = np.maximum(sums[3 + k : 3 + 2 * k] / count - y_mean * y_mean, 0.0)
        cov = sums[3 + 2 * k :] / count - f_mean * y_mean
        norm = np.sqrt(f_var * y_var)
        corr = np.where(norm > 0.0, cov / np.where(norm > 0.0, norm, 1.0), 0.0)
        best = np.argmax(np.abs(corr), axis=0)[None, :]
        y_var_b = np.take_along_axis(y_var, best, 0)[0]
        denominator = y_var_b + self._min_var
        scale = np.where(
            denominator > 0.0,
            -np.take_along_axis(cov, best, 0)[0] / np.where(denominator > 0.0, denominator, 1.0),
            0.0,
        )
        level = self._accel_level.process(np.stack((np.ones(n), y[0])))
        deviation = np.take_along_axis(y, best, 0)[0] - level[1] / level[0]
        combined = f + self._centre[0] + scale * deviation
        filtered = self._secondary.process(combined).mean
        return AccelAidedOutput(
            filtered, self._shifts[best[0]], scale, np.take_along_axis(corr, best, 0)[0]
        )

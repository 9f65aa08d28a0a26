"""Biased quadratic mean filter, QMF (report section 1.4.2, eq. 1.2-1.7).

The report's load cell gives negative forces and eq. 1.4 reads
y = -sqrt(mean((x + K)^2)) - K. Here lateral force is positive (F_lat = mu F_N,
eq. 1.1), so the mirrored form is used: y = sqrt(sum w (x + K)^2 / sum w) - K, with Hann
weights w. By eq. 1.5/1.6 this equals sqrt(sigma^2 + (mu + K)^2) - K, where mu and sigma^2
are the Hann-weighted window mean and variance; it is evaluated in that form as
y = mu + sigma^2 / (sqrt(sigma^2 + a^2) + a), a = mu + K (no cancellation for a >= 0).

Bias adaptation (eq. 1.7). Eq. 1.7 says mu_j = sqrt((A + K)^2 - sigma_j^2) - K: the mean
falls as the variance rises, with slope d mu / d sigma^2 = -1 / (2 (mu + K)). K is found
from the long-run regression slope b of the window mean on the window variance, both
band-passed (exponential smoothing ``bias_smoothing_s`` minus ``bias_detrend_s``) so that
only their low-frequency oscillations count, not friction level changes:
K = -1 / (2 b) - mean(mu), over an exponentially forgetting history of
``bias_time_constant_s``. (The closed form that makes (mu_j + K)^2 + sigma_j^2 most
constant, K = -Cov(mu^2 + sigma^2, mu) / (2 Var mu), is pulled towards K = -mean(mu) by
the estimation noise of mu_j, which makes the output insensitive to the friction level;
noise in the variance instead pulls the slope form towards K -> infinity, the plain
arithmetic mean.) The slope is a ridge regression towards the slope b0 = -1 / (2 (mean(mu)
+ K0)) of the initial bias K0: b = (f Cov + b0 s0^2) / (f V + s0^2), with V the long-run
variance of the band-passed window variance, f = 1 - exp(-t / tau) the share of a time
constant seen so far and s0 = ``bias_prior_variance_std_n2``, so K starts at K0 and stays
near it while the variance hardly oscillates. K is clamped to [bias_min_n,
bias_max_n]; a slope >= 0 gives bias_max_n.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.errors import ConfigError
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.hann_mean import MovingStats
from friction_sensing.sample_quality import as_batch
from friction_sensing.validation import (
    require_non_negative,
    require_number,
    require_positive,
    seconds_to_samples,
)

MIN_COVERAGE_FOR_ADAPTATION = 0.5
"""Windows with a smaller share of good samples do not update the bias."""
MIN_RADIUS_N = 1.0
"""Smallest mu + K [N] used for the prior slope."""


@dataclass(frozen=True)
class BiasedQmfConfig:
    """Parameters of the biased QMF; durations in s, forces in N."""

    window_s: float = 0.25
    initial_bias_n: float = 0.0
    adapt_bias: bool = True
    bias_time_constant_s: float = 60.0
    bias_smoothing_s: float = 0.25
    bias_detrend_s: float = 2.0
    bias_prior_variance_std_n2: float = 500.0
    bias_min_n: float = 0.0
    bias_max_n: float = 1.0e5

    def __post_init__(self) -> None:
        require_positive('biased_qmf.window_s', self.window_s)
        require_number('biased_qmf.initial_bias_n', self.initial_bias_n)
        if not isinstance(self.adapt_bias, bool):
            raise ConfigError(f'biased_qmf.adapt_bias must be a bool, got {self.adapt_bias!r}')
        require_positive('biased_qmf.bias_time_constant_s', self.bias_time_constant_s)
        require_positive('biased_qmf.bias_smoothing_s', self.bias_smoothing_s)
        require_positive('biased_qmf.bias_detrend_s', self.bias_detrend_s)
        require_non_negative(
            'biased_qmf.bias_prior_variance_std_n2', self.bias_prior_variance_std_n2
        )
        if not self.bias_smoothing_s < self.bias_detrend_s < self.bias_time_constant_s:
            raise ConfigError(
                'biased_qmf needs bias_smoothing_s < bias_detrend_s < bias_time_constant_s'
            )
        low = require_number('biased_qmf.bias_min_n', self.bias_min_n)
        high = require_number('biased_qmf.bias_max_n', self.bias_max_n)
        if not low <= self.initial_bias_n <= high:
            raise ConfigError(
                f'biased_qmf.initial_bias_n = {self.initial_bias_n} must lie in '
                f'[bias_min_n, bias_max_n] = [{low}, {high}]'
            )


class QmfOutput(NamedTuple):
    """Per-sample output of the biased QMF."""

    force_n: np.ndarray
    bias_n: np.ndarray


def biased_quadratic_mean(
    mean: np.ndarray, variance: np.ndarray, bias: np.ndarray | float
) -> np.ndarray:
    """Eq. 1.5 mirrored for positive force: sqrt(sigma^2 + (mu + K)^2) - K, stably."""
    a = mean + bias
    root = np.sqrt(variance + a * a)
    denominator = root + a
    safe = np.where(denominator > 0.0, denominator, 1.0)
    lift = np.where(a >= 0.0, np.where(denominator > 0.0, variance / safe, 0.0), root - a)
    return mean + lift


class BiasedQuadraticMeanFilter:
    """Streaming Hann-weighted biased QMF with optional bias adaptation (eq. 1.4-1.7).

    Bad samples get zero weight in the window (see ``hann_mean.MovingStats``).
    """

    def __init__(self, config: BiasedQmfConfig, sample_rate_hz: float) -> None:
        self._config = config
        window = seconds_to_samples('biased_qmf.window_s', config.window_s, sample_rate_hz)
        self._stats = MovingStats(window)
        self._fast = ExponentialSum(forgetting_factor(config.bias_smoothing_s, sample_rate_hz), 3)
        self._slow = ExponentialSum(forgetting_factor(config.bias_detrend_s, sample_rate_hz), 3)
        self._long = ExponentialSum(
            forgetting_factor(config.bias_time_constant_s, sample_rate_hz), 4
        )
        self._centre: float | None = None
        self.bias_n = float(config.initial_bias_n)

    def process(self, x: np.ndarray, good: np.ndarray | None = None) -> QmfOutput:
        """Filter one batch of lateral force [N]; ``good`` marks usable samples."""
        x = as_batch('x', x)
        stats = self._stats.process(x, good)
        if self._config.adapt_bias and x.shape[0] > 0:
            bias = self._adapt(stats.mean, stats.variance, stats.coverage)
        else:
            bias = np.full(x.shape[0], self.bias_n)
        return QmfOutput(biased_quadratic_mean(stats.mean, stats.variance, bias), bias)

    def _adapt(self, mean: np.ndarray, variance: np.ndarray, coverage: np.ndarray) -> np.ndarray:
        cfg = self._config
        v = (coverage >= MIN_COVERAGE_FOR_ADAPTATION).astype(np.float64)
        if self._centre is None:
            if not v.any():
                return np.full(mean.shape[0], self.bias_n)
            self._centre = float(mean[np.argmax(v > 0)])
        m = np.where(v > 0, mean - self._centre, 0.0)
        s = np.where(v > 0, variance, 0.0)
        channels = np.stack((v, v * m, v * s))
        fast = _ratios(self._fast.process(channels))
        slow = _ratios(self._slow.process(channels))
        dm = fast[0] - slow[0]
        ds = fast[1] - slow[1]
        long_sums = self._long.process(np.stack((v, v * dm * ds, v * ds * ds, v * m)))
        covariance, spread, level = _ratios(long_sums)
        fill = long_sums[0] * (1.0 - self._long.factor)
        covariance = fill * covariance
        spread = fill * spread
        radius0 = np.maximum(level + self._centre + cfg.initial_bias_n, MIN_RADIUS_N)
        prior = cfg.bias_prior_variance_std_n2**2
        numerator = 0.5 * prior / radius0 - covariance
        denominator = spread + prior
        positive = (numerator > 0.0) & (denominator > 0.0)
        gain = np.where(positive, numerator / np.where(positive, denominator, 1.0), 1.0)
        radius = np.where(positive, 0.5 / gain, np.inf)
        bias = np.clip(radius - (level + self._centre), cfg.bias_min_n, cfg.bias_max_n)
        self.bias_n = float(bias[-1])
        return bias


def _ratios(sums: np.ndarray) -> np.ndarray:
    """Weighted means sums[1:] / sums[0], zero where the weight sum is zero."""
    weight = sums[0]
    positive = weight > 0.0
    return np.where(positive, sums[1:] / np.where(positive, weight, 1.0), 0.0)

"""Friction coefficient from the lateral force and its uncertainty (report eq. 1.1).

mu = F_lat / F_N with the constant normal force F_N of the pneumatic dashpot
(section 1.2.2). The published mu is the exponentially weighted mean of F_filtered / F_N
over ``smoothing_time_constant_s`` (bad samples weightless; 0 publishes F_filtered / F_N
itself): the surface estimate for display and logging. The change detector tests the
unsmoothed F_filtered / F_N, so the smoothing does not delay the decision. The
uncertainty is the standard error of the mean of the unfiltered mu = F / F_N over a
rectangular window: mu_sigma = s / sqrt(n), s the sample standard deviation of the n
good samples in the window. It treats the samples as independent, so for strongly
coloured noise it is a lower bound. With fewer than two good samples in the window the
last value is held (0 before the first estimate).
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.hann_mean import MovingStats
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.validation import (
    require_non_negative,
    require_positive,
    seconds_to_samples,
)


@dataclass(frozen=True)
class FrictionConfig:
    """Normal force [N] and uncertainty window [s]."""

    normal_force_n: float = 1500.0
    sigma_window_s: float = 0.5
    smoothing_time_constant_s: float = 0.5

    def __post_init__(self) -> None:
        require_positive('friction.normal_force_n', self.normal_force_n)
        require_positive('friction.sigma_window_s', self.sigma_window_s)
        require_non_negative(
            'friction.smoothing_time_constant_s', self.smoothing_time_constant_s
        )


class FrictionOutput(NamedTuple):
    """Per-sample friction coefficient and its standard error."""

    mu: np.ndarray
    mu_sigma: np.ndarray


class FrictionEstimator:
    """mu = F_lat / F_N (eq. 1.1), smoothed for publication, with a running standard
    error."""

    def __init__(self, config: FrictionConfig, sample_rate_hz: float) -> None:
        self._normal_force = config.normal_force_n
        window = seconds_to_samples(
            'friction.sigma_window_s', config.sigma_window_s, sample_rate_hz, 2
        )
        self._stats = MovingStats(window, kernel='rect')
        self._sigma_hold = LastGoodHold()
        tau = config.smoothing_time_constant_s
        self._smoothing = (
            ExponentialSum(forgetting_factor(tau, sample_rate_hz), 2) if tau > 0 else None
        )
        self._mu_hold = LastGoodHold()

    def process(
        self,
        filtered_force: np.ndarray,
        raw_force: np.ndarray,
        good: np.ndarray | None = None,
    ) -> FrictionOutput:
        """Published mu from the filtered force [N]; mu_sigma from the raw force [N]
        (``good`` mask)."""
        filtered_force = as_batch('filtered_force', filtered_force)
        raw_force = as_batch('raw_force', raw_force, filtered_force.shape[0])
        stats = self._stats.process(raw_force / self._normal_force, good)
        enough = stats.count >= 2
        standard_error = np.sqrt(stats.variance / np.maximum(stats.count - 1.0, 1.0))
        mu_sigma = self._sigma_hold.process(standard_error, enough)
        mu = filtered_force / self._normal_force
        if self._smoothing is not None:
            ok = good_samples(mu, good)
            sums = self._smoothing.process(np.stack((ok, np.where(ok, mu, 0.0))))
            have = sums[0] > 0.0
            mu = self._mu_hold.process(sums[1] / np.where(have, sums[0], 1.0), have)
        return FrictionOutput(mu, mu_sigma)

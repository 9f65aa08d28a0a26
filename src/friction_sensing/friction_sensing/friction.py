"""Friction coefficient from the lateral force and its uncertainty (report eq. 1.1).

mu = F_lat / F_N with the constant normal force F_N of the pneumatic dashpot
(section 1.2.2). The uncertainty is the standard error of the mean of the unfiltered
mu = F / F_N over a rectangular window: mu_sigma = s / sqrt(n), s the sample standard
deviation of the n good samples in the window. It treats the samples as independent, so
for strongly coloured noise it is a lower bound. With fewer than two good samples in the
window the last value is held (0 before the first estimate).
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.hann_mean import MovingStats
from friction_sensing.sample_quality import LastGoodHold, as_batch
from friction_sensing.validation import require_positive, seconds_to_samples


@dataclass(frozen=True)
class FrictionConfig:
    """Normal force [N] and uncertainty window [s]."""

    normal_force_n: float = 1500.0
    sigma_window_s: float = 0.5

    def __post_init__(self) -> None:
        require_positive('friction.normal_force_n', self.normal_force_n)
        require_positive('friction.sigma_window_s', self.sigma_window_s)


class FrictionOutput(NamedTuple):
    """Per-sample friction coefficient and its standard error."""

    mu: np.ndarray
    mu_sigma: np.ndarray


class FrictionEstimator:
    """mu = F_lat / F_N (eq. 1.1) with a running standard error."""

    def __init__(self, config: FrictionConfig, sample_rate_hz: float) -> None:
        self._normal_force = config.normal_force_n
        window = seconds_to_samples(
            'friction.sigma_window_s', config.sigma_window_s, sample_rate_hz, 2
        )
        self._stats = MovingStats(window, kernel='rect')
        self._sigma_hold = LastGoodHold()

    def process(
        self,
        filtered_force: np.ndarray,
        raw_force: np.ndarray,
        good: np.ndarray | None = None,
    ) -> FrictionOutput:
        """mu from the filtered force [N]; mu_sigma from the raw force [N] (``good`` mask)."""
        filtered_force = as_batch('filtered_force', filtered_force)
        raw_force = as_batch('raw_force', raw_force, filtered_force.shape[0])
        stats = self._stats.process(raw_force / self._normal_force, good)
        enough = stats.count >= 2
        standard_error = np.sqrt(stats.variance / np.maximum(stats.count - 1.0, 1.0))
        mu_sigma = self._sigma_hold.process(standard_error, enough)
        return FrictionOutput(filtered_force / self._normal_force, mu_sigma)

"""Fused filter (the default): the Hann mean of §1.4.2 plus the biased-QMF variance term of
eq. 1.5 with a bias proportional to the level and to the speed.

To first order eq. 1.5 is y = mu + sigma^2 / (2 (mu + K)); with K = mu (v / (2 gamma v_ref)
- 1) it becomes

    y = mu + gamma * (v_ref / max(v, v_min)) * max(sigma^2 - sigma_n^2, 0) / mu

with mu, sigma^2 the Hann-weighted window mean and variance, sigma_n^2 the load-cell noise
variance, the term limited to ``max_correction`` times the mean (none where mu <= 0).
``gamma`` (``variance_gain``) plays the role of K in eq. 1.4; 0 gives the Hann mean. Why
the two factors: the package README (EstimationStage). Bad force samples get zero weight.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.hann_mean import MovingStats
from friction_sensing.sample_quality import as_batch
from friction_sensing.validation import require_non_negative, require_positive, seconds_to_samples


@dataclass(frozen=True)
class FusedConfig:
    """Parameters of the fused filter; durations in s, forces in N, speeds in m/s."""

    window_s: float = 0.15
    variance_gain: float = 1.0
    reference_speed_mps: float = 13.4
    min_speed_mps: float = 2.0
    noise_variance_n2: float = 225.0
    max_correction: float = 1.0

    def __post_init__(self) -> None:
        require_positive('fused.window_s', self.window_s)
        require_non_negative('fused.variance_gain', self.variance_gain)
        require_positive('fused.reference_speed_mps', self.reference_speed_mps)
        require_positive('fused.min_speed_mps', self.min_speed_mps)
        require_non_negative('fused.noise_variance_n2', self.noise_variance_n2)
        require_non_negative('fused.max_correction', self.max_correction)


class FusedOutput(NamedTuple):
    """Per-sample output of the fused filter."""

    force_n: np.ndarray
    mean_n: np.ndarray
    """Hann-weighted window mean."""
    correction_n: np.ndarray
    """Variance term added to the mean."""


class FusedFilter:
    """Streaming fused filter (Hann mean + speed-aware biased-QMF variance term)."""

    def __init__(self, config: FusedConfig, sample_rate_hz: float) -> None:
        self._config = config
        window = seconds_to_samples('fused.window_s', config.window_s, sample_rate_hz, 2)
        self._stats = MovingStats(window)

    def process(
        self, x: np.ndarray, speed_mps: np.ndarray, good: np.ndarray | None = None
    ) -> FusedOutput:
        """Filter one batch of lateral force [N] at the given speeds [m/s]."""
        cfg = self._config
        x = as_batch('x', x)
        speed = as_batch('speed_mps', speed_mps, x.shape[0])
        stats = self._stats.process(x, good)
        excess = np.maximum(stats.variance - cfg.noise_variance_n2, 0.0)
        speed_factor = cfg.reference_speed_mps / np.maximum(
            np.nan_to_num(speed, nan=cfg.min_speed_mps), cfg.min_speed_mps
        )
        level = np.maximum(stats.mean, 0.0)
        limit = cfg.max_correction * level
        gain = cfg.variance_gain * speed_factor * excess
        # gain / level, limited to max_correction * level (also where level is ~0)
        correction = np.where(gain < limit * level, gain / np.where(level > 0, level, 1), limit)
        return FusedOutput(stats.mean + correction, stats.mean, correction)

"""Fused filter: Hann mean plus the biased-QMF variance term with a speed-aware bias.

The biased QMF (eq. 1.5) is y = sqrt(sigma^2 + (mu + K)^2) - K, to first order in the
window variance y = mu + sigma^2 / (2 (mu + K)): the variance of the force, which rises
as its mean falls (section 1.3.2), is added back to the window mean. This filter fuses
the Hann-weighted mean of section 1.4.2 with that variance term, using a bias that is
proportional to the level and to the speed, K = mu (v / (2 gamma v_ref) - 1):

    y = mu + gamma * (v_ref / max(v, v_min)) * max(sigma^2 - sigma_n^2, 0) / mu

with mu, sigma^2 the Hann-weighted window mean and variance of the force, v the speed,
sigma_n^2 the load-cell noise variance (which carries no friction information); the
term is limited to ``max_correction`` times the mean (no correction where mu <= 0). Why the
two factors: the force lost to the wheel's bouncing is a fixed share of mu F_N whatever
mu is (the whole force scales with mu, eq. 1.1), so the correction must scale with the
level, which a constant K of eq. 1.4 does not; and the lateral force rebuilds over the
tire's relaxation length after every unloading, so the lost share per unit of normal
force variation falls as the time to cross that length, 1/v, falls. ``gamma`` is the
measurement system's constant (the role K plays in eq. 1.4); ``variance_gain = 0`` gives
the Hann mean. The output reacts like the Hann mean (delay about half the window).

Bad force samples get zero weight in the window; bad speeds are held by the caller.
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

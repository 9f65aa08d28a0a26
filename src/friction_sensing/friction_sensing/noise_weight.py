"""Online noise weight of the weighted CUSUM (``adaptive_noise_window_s`` > 0; issue 14, 3).

The CUSUM weighs each sample by 1 / s_k^2 with s_k = ``mu_sigma_gain`` mu_sigma_k (eq. 1.12).
This estimates on the road how far the filtered mu actually spreads about the detector's
level, in units of s_k: the exponentially weighted mean (time constant
``adaptive_noise_window_s``) of |y_k - level_k| / s_k, clipped at ``CLIP`` so that a surface
change counts as a bounded outlier, times sqrt(pi / 2) (a Gaussian's sigma per mean absolute
deviation). Only samples at least ``min_reference_s`` after the last switch, with a level,
count; the weighted CUSUM feeds it the samples while the decision is high and multiplies
the entering test's s_k by max(1, ratio): a rough stretch raises the evidence needed to
decide low, and the weight never falls below the configured gain. The leaving test keeps
the configured weight (docs/design/held-out-worlds.md says why).
"""

import numpy as np

from friction_sensing.detector_config import ChangeDetectorConfig
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.validation import seconds_to_samples

CLIP = 10.0
"""Largest |y - level| / s_k one sample contributes."""
SIGMA_PER_MEAN_ABS = float(np.sqrt(np.pi / 2.0))


class NoiseWeight:
    """Running ratio of the realised spread of mu to the assumed s_k, across batches.

    ``factors`` looks ahead over the rest of a batch without moving the state; ``commit``
    then takes in the samples up to the next switch, so that the samples after it are
    judged with the switch's time.
    """

    def __init__(self, config: ChangeDetectorConfig, sample_rate_hz: float) -> None:
        self._sums = ExponentialSum(
            forgetting_factor(config.adaptive_noise_window_s, sample_rate_hz), 2
        )
        self._guard = seconds_to_samples(
            'change_detector.min_reference_s', config.min_reference_s, sample_rate_hz, 0
        )
        self._inputs = np.zeros((2, 0))

    def factors(
        self, y: np.ndarray, v: np.ndarray, sigma: np.ndarray, level: np.ndarray,
        time: np.ndarray, last_switch: int | None,
    ) -> np.ndarray:
        """Factor >= 1 on s_k per sample of ``y`` (usable ``v``, assumed ``sigma``, the
        detector's ``level``, absolute ``time``), given no switch after ``last_switch``."""
        settled = v & np.isfinite(level) & np.isfinite(sigma)
        if last_switch is not None:
            settled &= time - last_switch >= self._guard
        residual = np.where(settled, np.abs(y - level) / np.where(settled, sigma, 1.0), 0.0)
        self._inputs = np.stack((settled.astype(np.float64), np.minimum(residual, CLIP)))
        start = self._sums.state
        sums = self._sums.process(self._inputs)
        self._sums.state = start
        have = sums[0] > 0.0
        ratio = SIGMA_PER_MEAN_ABS * sums[1] / np.where(have, sums[0], 1.0)
        return np.where(have, np.maximum(ratio, 1.0), 1.0)

    def commit(self, count: int) -> None:
        """Take in the first ``count`` samples of the last ``factors`` call."""
        self._sums.process(self._inputs[:, :count])

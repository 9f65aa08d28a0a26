"""Likelihood-ratio test (``method = "lrt"``, report eq. 1.12-1.13) of the recent test window
against the reference level (``reference_test``).

With the Gaussian model of eq. 1.12 the log-likelihood of the n samples of the test window,
with sample mean ybar and (MLE) variance s^2, is L(mu, var) = -n/2 ln(2 pi var)
- n (s^2 + (ybar - mu)^2) / (2 var). The restricted parameter is the reference
theta_r = (mu_r, var_r); the unrestricted MLE is theta = (ybar, var_r) with
``variance_mode = "reference"`` (a test on the level only) or (ybar, s^2) with
``variance_mode = "window"`` (level and spread). Lambda = -2 (L(theta_r) - L(theta))
(eq. 1.13), with n the effectively independent samples: the good samples in the window
divided by ``decorrelation_s`` in samples.
"""

import numpy as np

from friction_sensing.reference_test import ReferenceTest, WindowBatch


def gaussian_log_likelihood(
    count: np.ndarray,
    sample_mean: np.ndarray,
    sample_variance: np.ndarray,
    mean: np.ndarray,
    variance: np.ndarray,
) -> np.ndarray:
    """Gaussian log-likelihood (log of eq. 1.12) of ``count`` samples with the given
    sample mean and MLE variance, under the parameters (mean, variance)."""
    spread = sample_variance + (sample_mean - mean) ** 2
    return -0.5 * count * (np.log(2.0 * np.pi * variance) + spread / variance)


def likelihood_ratio(
    count: np.ndarray,
    mean: np.ndarray,
    variance: np.ndarray,
    ref_mean: np.ndarray,
    ref_variance: np.ndarray,
    free_variance: np.ndarray,
) -> np.ndarray:
    """Lambda of eq. 1.13: ``count`` independent samples of the given mean and variance,
    the reference (ref_mean, ref_variance) against the MLE (mean, free_variance)."""
    restricted = gaussian_log_likelihood(count, mean, variance, ref_mean, ref_variance)
    free = gaussian_log_likelihood(count, mean, variance, mean, free_variance)
    return -2.0 * (restricted - free)


class LikelihoodRatioTest(ReferenceTest):
    """Lambda per sample, fired above ``threshold``; the change starts at the step
    position that explains the test-window mean."""

    @property
    def threshold(self) -> float:
        return self._config.threshold

    def _statistic(
        self, ctx: WindowBatch, pos: int, established: np.ndarray, ref_mean: np.ndarray,
        ref_variance: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        cfg = self._config
        armed = established & ctx.has_test[pos:]
        variance = ctx.test_variance[pos:]
        if cfg.variance_mode == 'window':
            free_variance = np.maximum(variance, cfg.min_sigma**2)
        else:
            free_variance = ref_variance
        stat = likelihood_ratio(ctx.count[pos:] / self._decorrelation, ctx.test_mean[pos:],
                                variance, ref_mean, ref_variance, free_variance)
        return armed, np.where(armed, stat, 0.0)

    def _onset(
        self, ctx: WindowBatch, pos: int, stop: int, time: np.ndarray, ref_mean: np.ndarray
    ) -> int:
        # a step at k0 inside the window moves the window mean by the share
        # (k - k0) / window of the way from the reference to the current value
        shift = ctx.y[pos + stop] - ref_mean[stop]
        moved = ctx.test_mean[pos + stop] - ref_mean[stop]
        share = float(np.clip(moved / shift, 0.0, 1.0)) if shift != 0 else 1.0
        return int(time[stop]) - round(share * self._window) + 1

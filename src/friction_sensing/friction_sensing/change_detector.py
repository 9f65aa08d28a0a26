"""Change detection on the filtered friction coefficient (report §1.4.5, eq. 1.12-1.13).

``ChangeDetector`` runs the configured method over the shared decision and events core
(``detection_core``): ``weighted_cusum`` (the default, ``weighted_cusum``), ``lrt``
(``likelihood_ratio``) or ``cusum`` (``cusum``), the last two on the shared reference test
(``reference_test``). Low friction is entered below ``mu_on_below`` and left above
``mu_off_at``, each decision held at least ``min_dwell_s``; one ``ChangeEvent`` per
switch, at the sample from which the new decision holds.
"""

import numpy as np

from friction_sensing.cusum import CusumTest
from friction_sensing.detection_core import ChangeEvent, DecisionCore, DetectorOutput
from friction_sensing.detector_config import ChangeDetectorConfig
from friction_sensing.likelihood_ratio import LikelihoodRatioTest, gaussian_log_likelihood
from friction_sensing.sample_quality import as_batch, good_samples
from friction_sensing.validation import seconds_to_samples
from friction_sensing.weighted_cusum import WeightedCusumDetector

__all__ = [
    'ChangeDetector', 'ChangeDetectorConfig', 'ChangeEvent', 'DetectorOutput',
    'gaussian_log_likelihood',
]


class ChangeDetector:
    """Streaming change detector with the hysteresis decision, one batch at a time.

    ``onset_lag_samples`` is the delay of the filter that produced mu: a change's
    estimated start (``ChangeEvent.change_index``) is moved back by it, to the sample
    where the wheel crossed the change.
    """

    def __init__(
        self, config: ChangeDetectorConfig, sample_rate_hz: float, onset_lag_samples: int = 0
    ) -> None:
        self._config = config
        window = seconds_to_samples(
            'change_detector.test_window_s', config.test_window_s, sample_rate_hz, 2
        )
        dwell = seconds_to_samples(
            'change_detector.min_dwell_s', config.min_dwell_s, sample_rate_hz, 0
        )
        core = DecisionCore(config, window, dwell, max(0, int(onset_lag_samples)))
        if config.method == 'weighted_cusum':
            self._weighted = WeightedCusumDetector(config, sample_rate_hz, core)
        else:
            test = LikelihoodRatioTest if config.method == 'lrt' else CusumTest
            self._test = test(config, sample_rate_hz, core, window)

    def process(
        self,
        mu: np.ndarray,
        valid: np.ndarray | None = None,
        mu_sigma: np.ndarray | None = None,
        speed_mps: np.ndarray | None = None,
    ) -> DetectorOutput:
        """Run the detector on one batch of filtered mu; ``valid`` marks usable samples,
        ``mu_sigma`` (the estimate's standard error) weights the ``weighted_cusum`` and
        ``speed_mps`` schedules its entering threshold."""
        y = as_batch('mu', mu)
        n = y.shape[0]
        v = good_samples(y, valid)
        yv = np.where(v, y, 0.0)
        channels = np.stack((v.astype(np.float64), yv, yv * yv))
        if self._config.method != 'weighted_cusum':
            return self._test.process(y, v, channels)
        sigma = None if mu_sigma is None else as_batch('mu_sigma', mu_sigma, n)
        speed = None if speed_mps is None else as_batch('speed_mps', speed_mps, n)
        enter = np.broadcast_to(self._config.weighted_enter_threshold(speed), (n,))
        return self._weighted.process(y, v, channels, sigma, enter)

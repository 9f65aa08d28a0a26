"""Parameters of the change detector (report §1.4.5) and of its low-friction decision.

One configuration for every method (``lrt``, ``cusum``, ``weighted_cusum``), as
``config/friction.yaml`` and the node's parameters give it.
"""

from dataclasses import dataclass

import numpy as np

from friction_sensing.errors import ConfigError
from friction_sensing.validation import (
    require_choice,
    require_in_range,
    require_non_negative,
    require_not_below,
    require_positive,
)
from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW

METHODS = ('lrt', 'cusum', 'weighted_cusum')
VARIANCE_MODES = ('reference', 'window')


@dataclass(frozen=True)
class ChangeDetectorConfig:
    """Parameters of the change detector and the low-friction decision."""

    method: str = 'weighted_cusum'
    variance_mode: str = 'reference'
    threshold: float = 45.0
    test_window_s: float = 0.75
    reference_time_constant_s: float = 5.0
    min_reference_s: float = 1.0
    decorrelation_s: float = 0.05
    min_sigma: float = 0.02
    cusum_drift: float = 0.5
    cusum_threshold: float = 10.0
    mu_on_below: float = MU_ON_BELOW
    mu_off_at: float = MU_OFF_AT
    min_dwell_s: float = 1.0
    weighted_enter_margin: float = 0.04
    weighted_exit_margin: float = 0.03
    weighted_span: float = 0.2
    weighted_threshold: float = 10.0
    weighted_reference_speed_mps: float = 13.4
    weighted_speed_exponent: float = 2.0
    weighted_min_speed_mps: float = 2.0
    weighted_max_speed_mps: float = 17.9
    mu_sigma_gain: float = 2.1
    adaptive_noise_window_s: float = 0.0

    def __post_init__(self) -> None:
        require_choice('change_detector.method', self.method, METHODS)
        require_choice('change_detector.variance_mode', self.variance_mode, VARIANCE_MODES)
        require_positive('change_detector.threshold', self.threshold)
        require_positive('change_detector.test_window_s', self.test_window_s)
        require_positive(
            'change_detector.reference_time_constant_s', self.reference_time_constant_s
        )
        require_non_negative('change_detector.min_reference_s', self.min_reference_s)
        require_positive('change_detector.decorrelation_s', self.decorrelation_s)
        require_positive('change_detector.min_sigma', self.min_sigma)
        require_non_negative('change_detector.cusum_drift', self.cusum_drift)
        require_positive('change_detector.cusum_threshold', self.cusum_threshold)
        on = require_in_range('change_detector.mu_on_below', self.mu_on_below, 0.0, 1.0)
        off = require_in_range('change_detector.mu_off_at', self.mu_off_at, 0.0, 1.0)
        require_not_below('change_detector.mu_off_at', off, 'mu_on_below', on)
        require_non_negative('change_detector.min_dwell_s', self.min_dwell_s)
        require_in_range('change_detector.weighted_enter_margin', self.weighted_enter_margin,
                         -0.5, 0.5)
        require_in_range('change_detector.weighted_exit_margin', self.weighted_exit_margin,
                         -0.5, 0.5)
        enter, leave = self.weighted_enter_mu, self.weighted_exit_mu
        if not 0.0 <= enter <= leave <= 1.0:
            raise ConfigError(
                f'change_detector: the weighted_cusum levels mu_on_below + '
                f'weighted_enter_margin = {enter:g} and mu_off_at + '
                f'weighted_exit_margin = {leave:g} must satisfy 0 <= enter <= exit <= 1'
            )
        require_positive('change_detector.weighted_span', self.weighted_span)
        require_positive('change_detector.weighted_threshold', self.weighted_threshold)
        require_positive('change_detector.weighted_reference_speed_mps',
                         self.weighted_reference_speed_mps)
        require_in_range('change_detector.weighted_speed_exponent',
                         self.weighted_speed_exponent, 0.0, 4.0)
        require_positive('change_detector.weighted_min_speed_mps', self.weighted_min_speed_mps)
        require_positive('change_detector.weighted_max_speed_mps', self.weighted_max_speed_mps)
        require_not_below('change_detector.weighted_max_speed_mps', self.weighted_max_speed_mps,
                          'weighted_min_speed_mps', self.weighted_min_speed_mps)
        require_positive('change_detector.mu_sigma_gain', self.mu_sigma_gain)
        require_non_negative('change_detector.adaptive_noise_window_s',
                             self.adaptive_noise_window_s)

    @property
    def weighted_enter_mu(self) -> float:
        """Midpoint m of the weighted CUSUM's entering test: mu_on_below + margin."""
        return self.mu_on_below + self.weighted_enter_margin

    @property
    def weighted_exit_mu(self) -> float:
        """Midpoint m of its leaving test: mu_off_at + margin."""
        return self.mu_off_at + self.weighted_exit_margin

    def weighted_enter_threshold(self, speed_mps: np.ndarray | None) -> np.ndarray | float:
        """Entering threshold h(v) of the weighted CUSUM per sample (``weighted_cusum``)."""
        if speed_mps is None or self.weighted_speed_exponent == 0.0:
            return self.weighted_threshold
        v = np.clip(np.nan_to_num(speed_mps, nan=0.0, posinf=0.0, neginf=0.0),
                    self.weighted_min_speed_mps, self.weighted_max_speed_mps)
        ratio = self.weighted_reference_speed_mps / v
        return self.weighted_threshold * ratio**self.weighted_speed_exponent

"""Parameters of the steering compensation (report §2.2): the lag search, the scale's
adaptation, the manoeuvre gate, the optional signal path (``steering_signals``) and the
source of the lateral demand (the lateral accelerometer, the yaw rate r as r * v, or the
steering wheel angle as kappa * v^2, ``kinematic_steering``)."""

from dataclasses import dataclass

import numpy as np

from friction_sensing.errors import ConfigError
from friction_sensing.validation import (
    require_choice,
    require_in_range,
    require_int,
    require_non_negative,
    require_not_below,
    require_number,
    require_positive,
)


@dataclass(frozen=True)
class SteeringCompensationConfig:
    """Parameters of the steering compensation; durations in s."""

    enabled: bool = True
    lpf_order: int = 2
    lpf_cutoff_hz: float = 4.0
    lag_min_s: float = 0.0
    lag_max_s: float = 0.25
    lag_step_s: float = 0.01
    delay_time_constant_s: float = 10.0
    initial_scale_n_per_mps2: float = 0.0
    scale_time_constant_s: float = 30.0
    scale_prior_accel_std_mps2: float = 0.05
    update_period_s: float = 0.02
    gate_force_n: float = 130.0
    gate_below_speed_mps: float = 12.0
    gate_hold_s: float = 0.25
    model: str = 'additive'
    min_speed_mps: float = 2.0
    initial_gain_m: float = 0.0
    gain_prior_curvature_std_per_m: float = 0.001
    regression_cutoff_hz: float = 0.0
    level_floor_n: float = 50.0
    max_relative_correction: float = 0.5
    gate_relative: float = 0.1
    lead_response_hz: float = 0.0
    lead_damping: float = 0.7
    lead_cutoff_hz: float = 3.0
    cross_axis_removal: bool = False
    cross_axis_low_hz: float = 5.0
    cross_axis_high_hz: float = 30.0
    cross_axis_time_constant_s: float = 60.0
    curvature_source: str = 'lateral_accel'
    yaw_rate_max_age_s: float = 0.1
    steering_angle_max_age_s: float = 0.1
    steering_ratio: float = 20.0
    wheelbase_m: float = 5.0
    steering_angle_offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ConfigError(f'steering.enabled must be a bool, got {self.enabled!r}')
        require_int('steering.lpf_order', self.lpf_order, minimum=1)
        require_positive('steering.lpf_cutoff_hz', self.lpf_cutoff_hz)
        low = require_number('steering.lag_min_s', self.lag_min_s)
        high = require_number('steering.lag_max_s', self.lag_max_s)
        require_not_below('steering.lag_max_s', high, 'lag_min_s', low)
        require_positive('steering.lag_step_s', self.lag_step_s)
        require_positive('steering.delay_time_constant_s', self.delay_time_constant_s)
        require_number('steering.initial_scale_n_per_mps2', self.initial_scale_n_per_mps2)
        require_positive('steering.scale_time_constant_s', self.scale_time_constant_s)
        require_non_negative(
            'steering.scale_prior_accel_std_mps2', self.scale_prior_accel_std_mps2
        )
        require_positive('steering.update_period_s', self.update_period_s)
        require_non_negative('steering.gate_force_n', self.gate_force_n)
        require_non_negative('steering.gate_below_speed_mps', self.gate_below_speed_mps)
        require_non_negative('steering.gate_hold_s', self.gate_hold_s)
        require_choice('steering.model', self.model, MODELS)
        require_positive('steering.min_speed_mps', self.min_speed_mps)
        require_number('steering.initial_gain_m', self.initial_gain_m)
        require_non_negative(
            'steering.gain_prior_curvature_std_per_m', self.gain_prior_curvature_std_per_m
        )
        require_non_negative('steering.regression_cutoff_hz', self.regression_cutoff_hz)
        require_positive('steering.level_floor_n', self.level_floor_n)
        max_share = require_positive(
            'steering.max_relative_correction', self.max_relative_correction
        )
        if max_share >= 1.0:
            raise ConfigError(
                f'steering.max_relative_correction = {max_share} must be below 1'
            )
        require_non_negative('steering.gate_relative', self.gate_relative)
        require_non_negative('steering.lead_response_hz', self.lead_response_hz)
        require_positive('steering.lead_damping', self.lead_damping)
        require_positive('steering.lead_cutoff_hz', self.lead_cutoff_hz)
        if not isinstance(self.cross_axis_removal, bool):
            raise ConfigError(
                f'steering.cross_axis_removal must be a bool, got {self.cross_axis_removal!r}'
            )
        low = require_positive('steering.cross_axis_low_hz', self.cross_axis_low_hz)
        high = require_positive('steering.cross_axis_high_hz', self.cross_axis_high_hz)
        if high <= low:
            raise ConfigError(
                f'steering.cross_axis_high_hz = {high} must be above cross_axis_low_hz = {low}'
            )
        require_positive(
            'steering.cross_axis_time_constant_s', self.cross_axis_time_constant_s
        )
        require_choice('steering.curvature_source', self.curvature_source, CURVATURE_SOURCES)
        for name in ('yaw_rate_max_age_s', 'steering_angle_max_age_s'):
            age = require_positive(f'steering.{name}', getattr(self, name))
            if age > MAX_SIGNAL_AGE_S:
                raise ConfigError(
                    f'steering.{name} = {age} must be at most {MAX_SIGNAL_AGE_S}'
                )
        for name, (low, high) in KINEMATIC_RANGES.items():
            require_in_range(f'steering.{name}', getattr(self, name), low, high)

    def initial_scale(self) -> float:
        """s0 of the additive model [N/(m/s^2)] or k0 of the relative one [m]."""
        if self.model == 'relative':
            return self.initial_gain_m
        return self.initial_scale_n_per_mps2

    def scale_prior_std(self) -> float:
        """a0 of the ridge prior, in the units of the model's regressor."""
        if self.model == 'relative':
            return self.gain_prior_curvature_std_per_m
        return self.scale_prior_accel_std_mps2

    def lags_samples(self, sample_rate_hz: float) -> np.ndarray:
        """Candidate lags in samples (rounded, duplicates removed, ascending)."""
        step = max(1, round(self.lag_step_s * sample_rate_hz))
        low = round(self.lag_min_s * sample_rate_hz)
        high = round(self.lag_max_s * sample_rate_hz)
        return np.unique(np.append(np.arange(low, high + 1, step), high))


MODELS = ('additive', 'relative')
"""``steering.model``: force minus s * a (section 2.2), or force / (1 + k * a / v^2)."""

CURVATURE_SOURCES = ('lateral_accel', 'yaw_rate', 'steering_angle')
"""``steering.curvature_source``: the lateral accelerometer alone (section 2.2), or the
lateral demand kappa * v^2 from a yaw rate r (r * v) or from the steering wheel angle
(kinematic bicycle model), the accelerometer where that signal is stale."""
MAX_SIGNAL_AGE_S = 1.0
"""Upper bound of ``steering.yaw_rate_max_age_s`` and ``steering_angle_max_age_s``: an
older sample of the curvature source is never used."""
KINEMATIC_RANGES = {
    'steering_ratio': (5.0, 40.0),
    'wheelbase_m': (2.0, 10.0),
    'steering_angle_offset_rad': (-1.0, 1.0),
}
"""Closed ranges of the kinematic bicycle model's parameters (``kinematic_steering``)."""

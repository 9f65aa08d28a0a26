"""The signal path of the steering compensation (report §2.2): cross-axis removal
(``cross_axis``), the Butterworth low-pass of force and lateral acceleration, an optional
lead that cancels the truck's roll/yaw response (``linear_filters.lead_sos``), the
curvature a / v^2 of the relative model, and the regression low-pass.

With ``curvature_source: yaw_rate`` the lateral demand is r * v = kappa * v^2 from the
yaw rate r [rad/s, positive left, REP-103] wherever r and v are usable, through the same
low-pass and no lead (body roll and sway do not reach it; kappa = r / v below
``min_speed_mps`` is taken at that speed); elsewhere it is the accelerometer's, whose
path keeps running so that the fallback has no start-up transient. With
``curvature_source: steering_angle`` r is the kinematic yaw rate kappa * v of the steering
wheel angle (``kinematic_steering``, converted by ``pipeline.SteeringStage``)."""

from typing import NamedTuple

import numpy as np

from friction_sensing.butterworth import ButterworthConfig, ButterworthLowPass
from friction_sensing.cross_axis import CrossAxisCanceller
from friction_sensing.linear_filters import StreamingFilter, lead_sos
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.steering_config import SteeringCompensationConfig
from friction_sensing.validation import require_below_nyquist


class Signals(NamedTuple):
    """Per-sample signals of :class:`SteeringSignals`."""

    correction: np.ndarray
    """Acceleration (additive) or curvature a / v^2 (relative) that the scale multiplies."""
    response: np.ndarray
    """Regression target: LPF force (additive) or its log (relative)."""
    regressor: np.ndarray
    """``correction`` through the regression LPF (or itself)."""
    from_yaw: np.ndarray | None
    """bool: ``correction`` comes from the yaw rate (None: no yaw-rate path configured)."""


class SteeringSignals:
    """The signal path of the compensation: cross-axis removal, LPF, lead, / v^2 and the
    regression LPF (module docstring); the cross-axis estimate updates every `period`."""

    def __init__(self, config: SteeringCompensationConfig, sample_rate_hz: float,
                 period: int) -> None:
        self._config = config
        lpf = ButterworthConfig(order=config.lpf_order, cutoff_hz=config.lpf_cutoff_hz)
        self._force_lpf = ButterworthLowPass(lpf, sample_rate_hz)
        self._accel_lpf = ButterworthLowPass(lpf, sample_rate_hz)
        self._lead = None
        if config.lead_response_hz > 0.0:
            require_below_nyquist('steering.lead_cutoff_hz', config.lead_cutoff_hz,
                                  sample_rate_hz)
            self._lead = StreamingFilter.from_sos(lead_sos(
                config.lead_response_hz, config.lead_damping, config.lead_cutoff_hz,
                sample_rate_hz,
            ))
        self._lead_started = False
        self._regression_lpf = None
        if config.regression_cutoff_hz > 0.0:
            regression = ButterworthConfig(order=2, cutoff_hz=config.regression_cutoff_hz)
            self._regression_lpf = (
                ButterworthLowPass(regression, sample_rate_hz),
                ButterworthLowPass(regression, sample_rate_hz),
            )
        self._speed_hold = LastGoodHold(config.min_speed_mps)
        self._demand_lpf = (
            ButterworthLowPass(lpf, sample_rate_hz)
            if config.curvature_source != 'lateral_accel' else None
        )
        self._cross_axis = None
        if config.cross_axis_removal:
            require_below_nyquist('steering.cross_axis_high_hz', config.cross_axis_high_hz,
                                  sample_rate_hz)
            self._cross_axis = CrossAxisCanceller(
                config.cross_axis_low_hz, config.cross_axis_high_hz,
                config.cross_axis_time_constant_s, period, sample_rate_hz,
            )

    def process(
        self,
        force: np.ndarray,
        lateral_accel: np.ndarray,
        vertical_accel: np.ndarray | None,
        speed_mps: np.ndarray | None,
        force_good: np.ndarray,
        accel_good: np.ndarray | None,
        vertical_good: np.ndarray | None,
        yaw_rate: np.ndarray | None = None,
        yaw_good: np.ndarray | None = None,
    ) -> Signals:
        """Signals of one batch; `force_good` marks the usable force samples, `yaw_good`
        the usable yaw rates [rad/s] (module docstring; None: none is)."""
        config = self._config
        n = force.shape[0]
        relative = config.model == 'relative'
        speed = None
        if relative or self._demand_lpf is not None:
            if speed_mps is None:
                user = 'the relative steering model' if relative else 'the yaw-rate demand'
                raise ValueError(f'{user} needs speed_mps')
            speed = as_batch('speed_mps', speed_mps, n)
        if self._cross_axis is not None:
            if vertical_accel is None:
                raise ValueError('steering.cross_axis_removal needs vertical_accel')
            vertical_accel = as_batch('vertical_accel', vertical_accel, n)
            accel_good = good_samples(lateral_accel, accel_good)
            lateral_accel, _ = self._cross_axis.process(
                lateral_accel, vertical_accel, accel_good,
                good_samples(vertical_accel, vertical_good),
            )
        response = self._force_lpf.process(force, force_good)
        correction = self._lead_filter(self._accel_lpf.process(lateral_accel, accel_good))
        from_yaw = None
        if self._demand_lpf is not None:
            from_yaw = np.zeros(n, dtype=bool)
            if yaw_rate is not None:
                yaw_rate = as_batch('yaw_rate', yaw_rate, n)
                from_yaw = good_samples(yaw_rate, yaw_good) & good_samples(speed)
                demand = self._demand_lpf.process(yaw_rate * speed, from_yaw)
                correction = np.where(from_yaw, demand, correction)
        if relative:
            speed = self._speed_hold.process(speed, np.isfinite(speed))
            correction = correction / np.maximum(speed, config.min_speed_mps) ** 2
            response = np.log(np.maximum(np.abs(response), config.level_floor_n))
        regressor = correction
        if self._regression_lpf is not None:
            response = self._regression_lpf[0].process(response)
            regressor = self._regression_lpf[1].process(correction)
        return Signals(correction, response, regressor, from_yaw)

    def _lead_filter(self, accel: np.ndarray) -> np.ndarray:
        """The vehicle-response lead on the LPF acceleration, if configured."""
        if self._lead is None or accel.shape[0] == 0:
            return accel
        if not self._lead_started:
            self._lead.hold_steady(accel[:1])
            self._lead_started = True
        return self._lead.process(accel[None, :])[0]

"""Steering compensation with the lateral accelerometer (report §2.2, Fig. 2.2).

The compensated force is F − s · a(t − d): a is the low-passed lateral acceleration
(``steering_signals``), the lag d in a configured range maximises |C(d)|, the correlation
coefficient of eq. 1.9–1.10 from exponentially forgetting co-moments, and the scale s
[N/(m/s²)] is the ridge-regularised long-run regression coefficient
s = (f Cov + s0 a0²) / (f Var + a0²). Lag and scale update every ``update_period_s`` at
absolute sample indices (§1.4.3 allows it) and hold in between. The ``relative`` model
divides instead: F / (1 + k a(t − d) / v²), k regressed from the log of the force.

Manoeuvre gate: where the correction |s · a| (or |k a / v²|) exceeds ``gate_force_n``
(``gate_relative``), for ``gate_hold_s`` after and below ``gate_below_speed_mps``, the
samples are returned as not good. Negative lags delay the output by −``lag_min`` samples.
The lateral demand is the accelerometer's or, with ``curvature_source: yaw_rate`` (or
``steering_angle``), r * v from the yaw rate (measured, or the steering angle's kinematic
one) where it is usable (``steering_signals``); ``from_yaw`` tells which one
each output sample's correction was taken from. Why these choices:
docs/design/friction_sensing.md and docs/design/curvature_compensation.md.
"""

from typing import NamedTuple

import numpy as np

from friction_sensing.delay_line import DelayLine
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.steering_config import SteeringCompensationConfig
from friction_sensing.steering_signals import SteeringSignals
from friction_sensing.validation import seconds_to_samples


class SteeringOutput(NamedTuple):
    """Per-sample output of the steering compensation."""

    force_n: np.ndarray
    good: np.ndarray
    lag_samples: np.ndarray
    scale: np.ndarray
    from_yaw: np.ndarray
    """bool: the correction came from the yaw rate."""


class SteeringCompensator:
    """Streaming steering compensation of the lateral force (section 2.2)."""

    def __init__(self, config: SteeringCompensationConfig, sample_rate_hz: float) -> None:
        self._config = config
        self._lags = config.lags_samples(sample_rate_hz)
        self.output_delay = max(0, -int(self._lags[0]))
        self._taps = self._lags + self.output_delay
        self._period = seconds_to_samples(
            'steering.update_period_s', config.update_period_s, sample_rate_hz
        )
        self._signals = SteeringSignals(config, sample_rate_hz, self._period)
        self._force_delay = DelayLine(self.output_delay, (3,), fill_with_first=True)
        self._signal_delay = DelayLine(int(self._taps[-1]), fill_with_first=True)
        self._regressor_delay = DelayLine(int(self._taps[-1]), fill_with_first=True)
        self._source_delay = (
            DelayLine(int(self._taps[-1])) if config.curvature_source != 'lateral_accel'
            else None
        )
        channels = 2 + 3 * len(self._lags)
        update_rate_hz = sample_rate_hz / self._period
        self._short = ExponentialSum(
            forgetting_factor(config.delay_time_constant_s, update_rate_hz), channels
        )
        self._long = ExponentialSum(
            forgetting_factor(config.scale_time_constant_s, update_rate_hz), channels
        )
        self._raw_hold = LastGoodHold()
        self._lag_hold = LastGoodHold()
        self._scale_hold = LastGoodHold(config.initial_scale())
        self._centre: tuple[float, float] | None = None
        self._gate_hold = round(config.gate_hold_s * sample_rate_hz)
        self._last_gated = -(10**18)
        self._index = 0

    def process(
        self,
        force: np.ndarray,
        lateral_accel: np.ndarray,
        force_good: np.ndarray | None = None,
        accel_good: np.ndarray | None = None,
        speed_mps: np.ndarray | None = None,
        vertical_accel: np.ndarray | None = None,
        vertical_good: np.ndarray | None = None,
        yaw_rate: np.ndarray | None = None,
        yaw_good: np.ndarray | None = None,
    ) -> SteeringOutput:
        """Compensate one batch of lateral force [N] with lateral acceleration [m/s^2] or
        the yaw rate [rad/s]; `speed_mps` limits the manoeuvre gate to low speed (module
        docstring) and is needed by the relative model and the yaw rate, `vertical_accel`
        [m/s^2] by the cross-axis removal."""
        force = as_batch('force', force)
        lateral_accel = as_batch('lateral_accel', lateral_accel, force.shape[0])
        n = force.shape[0]
        ok = good_samples(force, force_good)
        signal, response, regressor, from_yaw = self._signals.process(
            force, lateral_accel, vertical_accel, speed_mps, ok, accel_good, vertical_good,
            yaw_rate, yaw_good,
        )
        config = self._config
        relative = config.model == 'relative'
        raw = self._raw_hold.process(force, ok)
        delayed = self._force_delay.process(
            np.stack((raw, response, ok.astype(np.float64))), (self.output_delay,)
        )[0]
        updates = np.flatnonzero((self._index + np.arange(n)) % self._period == 0)
        lag_index = np.full(n, np.nan)
        scale = np.full(n, np.nan)
        if updates.size:
            lag_index[updates], scale[updates] = self._update(
                delayed[1, updates],
                self._regressor_delay.read(regressor, self._taps[:, None], updates),
            )
        is_update = np.isfinite(scale)
        lag_index = self._lag_hold.process(lag_index, is_update).astype(np.intp)
        scale = self._scale_hold.process(scale, is_update)
        self._regressor_delay.store(regressor)
        shifted = self._signal_delay.read(signal, self._taps[lag_index])
        self._signal_delay.store(signal)
        if self._source_delay is None or from_yaw is None:
            from_yaw = np.zeros(n, dtype=bool)
        else:
            source = from_yaw.astype(np.float64)
            from_yaw = self._source_delay.read(source, self._taps[lag_index]) > 0.5
            self._source_delay.store(source)
        if relative:
            limit = config.max_relative_correction
            share = np.clip(scale * shifted, -limit, limit)
            compensated = delayed[0] / (1.0 + share)
            gated = self._gate(share, config.gate_relative, speed_mps)
        else:
            correction = scale * shifted
            compensated = delayed[0] - correction
            gated = self._gate(correction, config.gate_force_n, speed_mps)
        good = (delayed[2] > 0.5) & ~gated
        self._index += n
        return SteeringOutput(compensated, good, self._lags[lag_index], scale, from_yaw)

    def _gate(
        self, correction: np.ndarray, limit: float, speed_mps: np.ndarray | None
    ) -> np.ndarray:
        """Samples inside a strong steering transient at low speed (module docstring)."""
        if limit <= 0.0 or correction.shape[0] == 0:
            return np.zeros(correction.shape[0], dtype=bool)
        time = self._index + np.arange(correction.shape[0])
        strong = np.abs(correction) > limit
        if speed_mps is not None:
            strong &= as_batch('speed_mps', speed_mps, correction.shape[0]) \
                < self._config.gate_below_speed_mps
        last = np.maximum.accumulate(np.where(strong, time, self._last_gated))
        self._last_gated = int(last[-1])
        return time - last <= self._gate_hold

    def _update(
        self, response: np.ndarray, regressor: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Lag index and scale at the update samples from the co-moments (eq. 1.9-1.10) of
        the response and the regressor at every candidate lag (:class:`Signals`)."""
        if self._centre is None:
            self._centre = (float(response[0]), float(regressor[0, 0]))
        f = response - self._centre[0]
        a = regressor - self._centre[1]
        channels = np.concatenate((np.stack((np.ones(f.shape[0]), f)), a, a * a, f * a))
        k = len(self._lags)
        short_cov, short_var = _co_moments(self._short.process(channels), k)
        long_sums = self._long.process(channels)
        long_cov, long_var = _co_moments(long_sums, k)
        # Weight of the data against the prior: share of a full time constant seen so far.
        fill = long_sums[0] * (1.0 - self._long.factor)
        positive = short_var > 0.0
        score = np.where(
            positive, np.abs(short_cov) / np.sqrt(np.where(positive, short_var, 1.0)), 0.0
        )
        best = np.argmax(score, axis=0)[None, :]
        prior = self._config.scale_prior_std() ** 2
        cov = fill * np.take_along_axis(long_cov, best, 0)[0]
        denominator = fill * np.take_along_axis(long_var, best, 0)[0] + prior
        s0 = self._config.initial_scale()
        scale = np.where(
            denominator > 0.0,
            (cov + s0 * prior) / np.where(denominator > 0.0, denominator, 1.0),
            s0,
        )
        return best[0].astype(np.float64), scale


def _co_moments(sums: np.ndarray, lags: int) -> tuple[np.ndarray, np.ndarray]:
    """Covariance of force and delayed acceleration and variance of the latter, per lag."""
    weight = sums[0]
    f_mean = sums[1] / weight
    a_mean = sums[2 : 2 + lags] / weight
    variance = np.maximum(sums[2 + lags : 2 + 2 * lags] / weight - a_mean * a_mean, 0.0)
    covariance = sums[2 + 2 * lags :] / weight - f_mean * a_mean
    return covariance, variance

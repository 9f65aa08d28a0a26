"""Steering compensation with the lateral accelerometer (report section 2.2, Figure 2.2).

Force and lateral acceleration are low-pass filtered (Butterworth). Their delay is the
lag d in a configurable range that maximises |C(d)|, the correlation coefficient of the
LPF force and the LPF acceleration delayed by d, from exponentially forgetting
co-moments (time constant ``delay_time_constant_s``), as in eq. 1.9-1.10 of the
accelerometer aided filter. The compensated force is the raw force minus
s * LPF acceleration delayed by d. The scale s [N/(m/s^2)] starts at ``initial_scale``
and adapts slowly: s = (f Cov_L + s0 a0^2) / (f Var_L + a0^2), with Cov_L, Var_L the
co-moments at lag d over ``scale_time_constant_s``, f = 1 - exp(-t / tau) the share of a
time constant seen so far and a0 = ``scale_prior_accel_std_mps2``, so s starts at s0,
stays near it while the truck drives straight and follows the regression coefficient
once the acceleration varies much more than a0.

The lag and the scale are updated every ``update_period_s`` (at absolute sample indices
that are multiples of the period, from co-moments of those samples) and held in
between, which the report allows (section 1.4.3: the delay may be updated less often).

Manoeuvre gate: during a strong steering transient the linear compensation leaves a
residual: the accelerometer lags the slip angle (the truck's yaw/roll response), and the
body sway it measures, which the force does not see, is subtracted with the scale
(README.md, the benchmark's ``causes`` section). Where the correction
|s * a| exceeds ``gate_force_n``, and for ``gate_hold_s`` after, the samples are returned
as not good (the filter then holds its estimate; ``gate_force_n = 0`` disables this). The
limit is a force, not a share of the measured force: on ice the force level falls with mu
while the steering noise of the accelerometer does not, and a share would gate most of an
icy road. The correction goes as a_y / v^2 (section 2.2), so the gate opens mainly at low
speed, and only below ``gate_below_speed_mps`` (when the speed is given): on a straight
icy skid pad at 50 mph body sway times the adapted scale exceeds 130 N, and a gate there
made the estimate invalid for 2 s over the ice.

Relative model (``model: relative``, an option). The steering changes the slip angle by
lever * a / v^2 and with it the force by a *share*, whatever mu is (the whole force scales
with mu, eq. 1.1): F = F0 (1 + k a / v^2) with one truck constant k [m]. The compensated
force is F / (1 + k a(t - d) / v^2) (|k a / v^2| limited to ``max_relative_correction``);
k is the regression coefficient of the log of the LPF force (floored at ``level_floor_n``)
on a / v^2, with the prior a0 = ``gain_prior_curvature_std_per_m`` and k0 =
``initial_gain_m``, so it needs no re-adapting when the speed or the surface changes, and
the gate closes where |k a / v^2| > ``gate_relative`` (a share, right on ice as on dry).

Signal path (:class:`SteeringSignals`): before the LPF the cross-axis share of the vertical
acceleration is removed from the lateral one (``cross_axis_removal``, ``cross_axis.py``);
after it an optional lead (``lead_response_hz``, ``linear_filters.lead_sos``) cancels the
truck's roll/yaw response, by which the accelerometer lags the slip angle (a negative
lag, which the causal search cannot reach); ``regression_cutoff_hz`` low-passes both
regression signals further (steering lies below 1 Hz, and noise in the regressor biases
the scale low).

A positive lag means the acceleration leads the force. Negative lags need future
acceleration samples: the output is then delayed by D = max(0, -lag_min) samples, and so
is the returned good mask. Bad force samples are held at the last good value (and stay
marked bad in the mask); bad acceleration samples are held inside the low-pass filter.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.butterworth import ButterworthConfig, ButterworthLowPass
from friction_sensing.cross_axis import CrossAxisCanceller
from friction_sensing.delay_line import DelayLine
from friction_sensing.errors import ConfigError
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.linear_filters import StreamingFilter, lead_sos
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.validation import (
    require_below_nyquist,
    require_choice,
    require_int,
    require_non_negative,
    require_not_below,
    require_number,
    require_positive,
    seconds_to_samples,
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


class SteeringOutput(NamedTuple):
    """Per-sample output of the steering compensation."""

    force_n: np.ndarray
    good: np.ndarray
    lag_samples: np.ndarray
    scale: np.ndarray


class Signals(NamedTuple):
    """Per-sample signals of :class:`SteeringSignals`."""

    correction: np.ndarray
    """Acceleration (additive) or curvature a / v^2 (relative) that the scale multiplies."""
    response: np.ndarray
    """Regression target: LPF force (additive) or its log (relative)."""
    regressor: np.ndarray
    """``correction`` through the regression LPF (or itself)."""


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
    ) -> Signals:
        """Signals of one batch; `force_good` marks the usable force samples."""
        config = self._config
        n = force.shape[0]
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
        if config.model == 'relative':
            if speed_mps is None:
                raise ValueError('the relative steering model needs speed_mps')
            speed = as_batch('speed_mps', speed_mps, n)
            speed = self._speed_hold.process(speed, np.isfinite(speed))
            correction = correction / np.maximum(speed, config.min_speed_mps) ** 2
            response = np.log(np.maximum(np.abs(response), config.level_floor_n))
        regressor = correction
        if self._regression_lpf is not None:
            response = self._regression_lpf[0].process(response)
            regressor = self._regression_lpf[1].process(correction)
        return Signals(correction, response, regressor)

    def _lead_filter(self, accel: np.ndarray) -> np.ndarray:
        """The vehicle-response lead on the LPF acceleration, if configured."""
        if self._lead is None or accel.shape[0] == 0:
            return accel
        if not self._lead_started:
            self._lead.hold_steady(accel[:1])
            self._lead_started = True
        return self._lead.process(accel[None, :])[0]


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
    ) -> SteeringOutput:
        """Compensate one batch of lateral force [N] with lateral acceleration [m/s^2];
        `speed_mps` limits the manoeuvre gate to low speed (module docstring) and is needed
        by the relative model, `vertical_accel` [m/s^2] by the cross-axis removal."""
        force = as_batch('force', force)
        lateral_accel = as_batch('lateral_accel', lateral_accel, force.shape[0])
        n = force.shape[0]
        ok = good_samples(force, force_good)
        signal, response, regressor = self._signals.process(
            force, lateral_accel, vertical_accel, speed_mps, ok, accel_good, vertical_good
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
        return SteeringOutput(compensated, good, self._lags[lag_index], scale)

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

"""The friction pipeline: steering compensation -> force filter -> mu -> change detector.

Report §1.4 and §2.2, in the three stages the three nodes run: ``SteeringStage``
(steering_compensation_node, §2.2), ``EstimationStage`` (filter_node, §1.4, eq. 1.1–1.10:
filtered force, published mu, its standard error, validity, speed) and ``DetectionStage``
(change_detector_node, eq. 1.12–1.13, on the filtered mu = filtered force / F_N).
``FrictionPipeline`` is exactly these three in sequence, so an offline run equals the
node graph by construction; every stage keeps its state, so any batch split gives the
same output. Flags: a sample's force is bad when ``flags & BAD_SAMPLE_FLAGS``, its
accelerations and speed when ``flags & BAD_CHANNEL_FLAGS``; non-finite or saturated
(|x| > ``MAX_ABS_VALUE``) values are bad whatever the flags say.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from friction_sensing.accel_aided import AccelAidedFilter
from friction_sensing.butterworth import ButterworthLowPass
from friction_sensing.change_detector import ChangeDetector, ChangeEvent
from friction_sensing.delay_line import DelayLine
from friction_sensing.errors import InputDataError
from friction_sensing.friction import FrictionEstimator
from friction_sensing.fused import FusedFilter
from friction_sensing.hann_mean import HannMovingMean
from friction_sensing.kinematic_steering import path_curvature
from friction_sensing.low_speed import LowSpeedSmoother
from friction_sensing.pipeline_config import FilterConfig, PipelineConfig
from friction_sensing.quadratic_mean import BiasedQuadraticMeanFilter
from friction_sensing.sample_quality import LastGoodHold, as_batch, good_samples
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.steering_compensation import SteeringCompensator
from friction_sensing.validation import seconds_to_samples

FLAG_SATURATED = 1
"""friction_msgs/WheelSamples.FLAG_SATURATED"""
FLAG_NON_FINITE = 2
"""friction_msgs/WheelSamples.FLAG_NON_FINITE"""
FLAG_DROPOUT_BEFORE = 4
"""friction_msgs/WheelSamples.FLAG_DROPOUT_BEFORE (informational)"""
FLAG_UNCOMPENSATED = 8
"""friction_msgs/WheelSamples.FLAG_UNCOMPENSATED"""
FLAG_TIME_NOT_INCREASING = 16
"""friction_msgs/WheelSamples.FLAG_TIME_NOT_INCREASING (informational)"""
BAD_SAMPLE_FLAGS = FLAG_SATURATED | FLAG_NON_FINITE | FLAG_UNCOMPENSATED
"""Flags that make a sample's lateral force unusable."""
BAD_CHANNEL_FLAGS = FLAG_SATURATED | FLAG_NON_FINITE
"""Flags that make a sample's accelerations and speed unusable."""

ForceFilter = Callable[
    [np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray
]
"""(force, force_good, vertical_accel, accel_good, speed) -> filtered force."""


def as_flags(name: str, flags: object, length: int) -> np.ndarray:
    """Flags as an unsigned integer array (uint8 and uint16 are kept, others -> uint16)."""
    if flags is None:
        return np.zeros(length, np.uint8)
    array = np.asarray(flags)
    if array.ndim != 1:
        raise InputDataError(f'{name} must be a 1-D array, got shape {array.shape}')
    if array.shape[0] != length:
        raise InputDataError(f'{name} has {array.shape[0]} samples, expected {length}')
    if array.dtype in (np.uint8, np.uint16):
        return array
    if array.dtype == bool:
        return array.astype(np.uint8)
    if not np.issubdtype(array.dtype, np.integer):
        raise InputDataError(f'{name} must be integers, got dtype {array.dtype}')
    if array.size and (array.min() < 0 or array.max() > 0xFFFF):
        raise InputDataError(f'{name} must lie in [0, 65535]')
    return array.astype(np.uint16)


@dataclass(frozen=True)
class Estimate:
    """Per-sample output of ``EstimationStage`` (one FrictionEstimate message)."""

    filtered_force_n: np.ndarray
    """Force filter output (distance-averaged at low speed); / F_N is the detector input."""
    mu: np.ndarray
    """Published mu: exponential mean of filtered_force_n / F_N (friction.py)."""
    mu_sigma: np.ndarray
    valid: np.ndarray
    """bool: the estimate is usable (speed and share of good force samples)."""
    speed_mps: np.ndarray
    """Speed of each sample (a bad one holds the last good), the detector's schedule."""


@dataclass(frozen=True)
class Detection:
    """Per-sample output of ``DetectionStage`` and the decision changes in the batch."""

    low_friction: np.ndarray
    """0/1 (uint8): low friction decided."""
    statistic: np.ndarray
    events: list[ChangeEvent]


@dataclass(frozen=True)
class PipelineOutput:
    """Per-sample outputs of one batch and the changes detected in it."""

    filtered_force_n: np.ndarray
    mu: np.ndarray
    mu_sigma: np.ndarray
    low_friction: np.ndarray
    """0/1 (uint8): low friction decided."""
    valid: np.ndarray
    """bool: the estimate is usable (speed and share of good force samples)."""
    events: list[ChangeEvent]


def build_force_filter(config: FilterConfig, sample_rate_hz: float) -> ForceFilter:
    """The filter selected by ``config.filter_type`` as a common callable."""
    if config.filter_type == 'accel_aided':
        aided = AccelAidedFilter(config.accel_aided, sample_rate_hz)
        return lambda f, fg, a, ag, v: aided.process(f, a, fg, ag).force_n
    if config.filter_type == 'biased_qmf':
        qmf = BiasedQuadraticMeanFilter(config.biased_qmf, sample_rate_hz)
        return lambda f, fg, a, ag, v: qmf.process(f, fg).force_n
    if config.filter_type == 'hann_mean':
        mean = HannMovingMean(config.hann_mean, sample_rate_hz)
        return lambda f, fg, a, ag, v: mean.process(f, fg)
    if config.filter_type == 'fused':
        fused = FusedFilter(config.fused, sample_rate_hz)
        return lambda f, fg, a, ag, v: fused.process(f, v, fg).force_n
    low_pass = ButterworthLowPass(config.butterworth, sample_rate_hz)
    return lambda f, fg, a, ag, v: low_pass.process(f, fg)


def filter_delay_samples(config: FilterConfig, sample_rate_hz: float) -> int:
    """Group delay of the selected force filter at low frequency, in samples.

    Used to place a detected change at the wheel crossing: a window filter's output
    reflects the middle of its window; the Butterworth low-pass lags by its DC group
    delay sum_k -cos(theta_k) / w_c over its poles w_c exp(i theta_k) (sqrt(2) / w_c for
    order 2).
    """
    fs = sample_rate_hz
    kind = config.filter_type
    if kind == 'butterworth':
        order = config.butterworth.order
        poles = np.pi * (2 * np.arange(1, order + 1) + order - 1) / (2 * order)
        delay_s = float(np.sum(-np.cos(poles))) / (2.0 * np.pi * config.butterworth.cutoff_hz)
        return round(delay_s * fs)
    if kind == 'accel_aided':
        aided = config.accel_aided
        shift = max(0, -min(aided.delays_samples))
        return shift + round(0.5 * (aided.smoothing_window_s + aided.secondary_window_s) * fs)
    window_s = {
        'hann_mean': config.hann_mean.window_s,
        'biased_qmf': config.biased_qmf.window_s,
        'fused': config.fused.window_s,
    }[kind]
    return round(0.5 * window_s * fs)


class SteeringStage:
    """Steering compensation stage (section 2.2) of ``steering_compensation_node``.

    With ``steering.enabled`` false the force and the flags pass through unchanged.
    Negative lags (``steering.lag_min_s < 0``) delay the compensated force, and its
    flags with it, by ``output_delay`` samples. With ``steering.curvature_source:
    yaw_rate`` a given yaw rate replaces the accelerometer where it is usable, with
    ``steering_angle`` the kinematic yaw rate kappa * v of a given steering wheel angle
    (``kinematic_steering``); ``yaw_samples`` of the ``samples`` output so far took their
    correction from it.
    """

    def __init__(self, config: PipelineConfig) -> None:
        self.config = config
        steering = config.steering
        fs = config.sample_rate_hz
        self._compensator = SteeringCompensator(steering, fs) if steering.enabled else None
        self.output_delay = 0 if self._compensator is None else self._compensator.output_delay
        self._delay = (
            DelayLine(self.output_delay, (2,), fill_with_first=True) if self.output_delay else None
        )
        self.samples = 0
        self.yaw_samples = 0

    def process(
        self,
        lateral_force_n: np.ndarray,
        lateral_accel_mps2: np.ndarray,
        vertical_accel_mps2: np.ndarray,
        speed_mps: np.ndarray,
        flags: np.ndarray | None,
        yaw_rate_radps: np.ndarray | None = None,
        yaw_good: np.ndarray | None = None,
        steering_angle_rad: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(compensated force [N], flags | FLAG_UNCOMPENSATED where it is not good); the
        vertical acceleration feeds ``steering.cross_axis_removal``; the yaw rate
        [rad/s, positive left] or the steering wheel angle [rad, counter-clockwise
        positive], per ``steering.curvature_source``, is used where finite, `yaw_good`
        (for either) and the speed good."""
        force = as_batch('lateral_force_n', lateral_force_n)
        n = force.shape[0]
        lateral = as_batch('lateral_accel_mps2', lateral_accel_mps2, n)
        vertical = as_batch('vertical_accel_mps2', vertical_accel_mps2, n)
        speed = as_batch('speed_mps', speed_mps, n)
        bits = as_flags('flags', flags, n)
        if self._compensator is None:
            return force.copy(), bits.copy()
        steering = self.config.steering
        force_good = good_samples(force, (bits & BAD_SAMPLE_FLAGS) == 0)
        channels_good = (bits & BAD_CHANNEL_FLAGS) == 0
        accel_good = good_samples(lateral, channels_good)
        vertical_good = good_samples(vertical, channels_good)
        yaw = None
        if steering.curvature_source == 'steering_angle':
            yaw_rate_radps = None
            if steering_angle_rad is not None:
                yaw_rate_radps = speed * path_curvature(
                    as_batch('steering_angle_rad', steering_angle_rad, n),
                    steering.steering_ratio, steering.wheelbase_m,
                    steering.steering_angle_offset_rad)
        if yaw_rate_radps is not None:
            yaw = as_batch('yaw_rate_radps', yaw_rate_radps, n)
            yaw_good = good_samples(yaw, yaw_good) & good_samples(speed, channels_good)
        out = self._compensator.process(
            force, lateral, force_good, accel_good, speed, vertical, vertical_good,
            yaw, yaw_good,
        )
        if self._delay is not None:
            delayed = self._delay.process(
                np.stack((bits.astype(np.float64), accel_good.astype(np.float64))),
                (self.output_delay,),
            )[0]
            bits = np.rint(delayed[0]).astype(bits.dtype)
            accel_good = delayed[1] > 0.5
        accel_good = accel_good | out.from_yaw
        self.yaw_samples += int(np.count_nonzero(out.from_yaw))
        self.samples += n
        bad = ~(out.good & accel_good)
        flags_out = np.where(bad, bits | FLAG_UNCOMPENSATED, bits).astype(bits.dtype)
        return out.force_n, flags_out


class EstimationStage:
    """Force filter and mu = F / F_N (section 1.4, eq. 1.1) of ``filter_node``."""

    def __init__(self, config: PipelineConfig) -> None:
        self.config = config
        fs = config.sample_rate_hz
        self._filter = build_force_filter(config.filter, fs)
        self._friction = FrictionEstimator(config.friction, fs)
        window = seconds_to_samples('validity.window_s', config.validity.window_s, fs)
        self._coverage = SlidingWindowSum(window, 1, 'rect')
        self._speed_hold = LastGoodHold()
        self._low_speed = LowSpeedSmoother(config.low_speed_smoothing, fs)

    def process(
        self,
        lateral_force_n: np.ndarray,
        vertical_accel_mps2: np.ndarray,
        speed_mps: np.ndarray,
        flags: np.ndarray | None,
    ) -> Estimate:
        """Estimate mu for one batch of equally long per-sample arrays."""
        force = as_batch('lateral_force_n', lateral_force_n)
        n = force.shape[0]
        vertical = as_batch('vertical_accel_mps2', vertical_accel_mps2, n)
        speed = as_batch('speed_mps', speed_mps, n)
        bits = as_flags('flags', flags, n)
        channels_ok = (bits & BAD_CHANNEL_FLAGS) == 0
        force_good = good_samples(force, (bits & BAD_SAMPLE_FLAGS) == 0)
        accel_good = good_samples(vertical, channels_ok)
        speed_good = good_samples(speed, channels_ok)
        held_speed = self._speed_hold.process(speed, speed_good)
        filtered = self._low_speed.process(
            self._filter(force, force_good, vertical, accel_good, held_speed),
            held_speed, force_good,
        )
        friction = self._friction.process(filtered, force, force_good)
        validity = self.config.validity
        good_count = self._coverage.process(force_good[None, :].astype(np.float64))[0]
        moving = speed_good & (speed >= validity.min_speed_mps)
        valid = moving & (good_count >= validity.min_coverage * self._coverage.window - 1e-9)
        return Estimate(filtered, friction.mu, friction.mu_sigma, valid, held_speed)


class DetectionStage:
    """Change detector and low-friction decision (section 1.4.5) of ``change_detector_node``.

    Event indices count samples since the stage started (a node adds its sequence base).
    """

    def __init__(self, config: PipelineConfig) -> None:
        self.config = config
        fs = config.sample_rate_hz
        self._detector = ChangeDetector(
            config.detector, fs, onset_lag_samples=filter_delay_samples(config.filter, fs)
        )

    def process(
        self, mu: np.ndarray, valid: np.ndarray | None, mu_sigma: np.ndarray | None = None,
        speed_mps: np.ndarray | None = None,
    ) -> Detection:
        """Run the detector on one batch of mu with its validity, standard error and the
        speed (which schedules the weighted CUSUM's entering threshold)."""
        out = self._detector.process(mu, valid, mu_sigma, speed_mps)
        return Detection(out.low_friction.astype(np.uint8), out.statistic, out.events)


class FrictionPipeline:
    """Streaming tire-road friction estimation and low-friction decision: the three
    stages in sequence."""

    def __init__(self, config: PipelineConfig | None = None) -> None:
        self.config = config or PipelineConfig()
        self.steering = SteeringStage(self.config)
        self.estimation = EstimationStage(self.config)
        self.detection = DetectionStage(self.config)

    def process(
        self,
        lateral_force_n: np.ndarray,
        lateral_accel_mps2: np.ndarray,
        vertical_accel_mps2: np.ndarray,
        speed_mps: np.ndarray,
        flags: np.ndarray | None = None,
        yaw_rate_radps: np.ndarray | None = None,
        steering_angle_rad: np.ndarray | None = None,
    ) -> PipelineOutput:
        """Process one batch of equally long per-sample arrays (the yaw rate [rad/s] is
        used with ``steering.curvature_source: yaw_rate`` only, the steering wheel angle
        [rad] with ``steering_angle`` only)."""
        force, bits = self.steering.process(lateral_force_n, lateral_accel_mps2,
                                            vertical_accel_mps2, speed_mps, flags,
                                            yaw_rate_radps,
                                            steering_angle_rad=steering_angle_rad)
        estimate = self.estimation.process(force, vertical_accel_mps2, speed_mps, bits)
        detection = self.detection.process(
            estimate.filtered_force_n / self.config.friction.normal_force_n,
            estimate.valid, estimate.mu_sigma, estimate.speed_mps,
        )
        return PipelineOutput(
            estimate.filtered_force_n,
            estimate.mu,
            estimate.mu_sigma,
            detection.low_friction,
            estimate.valid,
            detection.events,
        )

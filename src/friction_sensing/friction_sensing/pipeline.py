"""The friction pipeline: steering compensation -> force filter -> mu -> change detector.

Sections 1.4 and 2.2 of the report. Inputs per sample: lateral force [N] (positive,
F_lat = mu F_N, eq. 1.1), lateral and vertical acceleration [m/s^2], speed [m/s] and
integer flags (nonzero = bad sample). Every stage keeps its state between batches, so
any split of the stream into batches gives the same output.
"""

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from friction_sensing.accel_aided import AccelAidedFilter
from friction_sensing.butterworth import ButterworthLowPass
from friction_sensing.change_detector import ChangeDetector, ChangeEvent
from friction_sensing.friction import FrictionEstimator
from friction_sensing.hann_mean import HannMovingMean
from friction_sensing.pipeline_config import FilterConfig, PipelineConfig
from friction_sensing.quadratic_mean import BiasedQuadraticMeanFilter
from friction_sensing.sample_quality import as_batch, good_samples
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.steering_compensation import SteeringCompensator
from friction_sensing.validation import seconds_to_samples

ForceFilter = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""(force, force_good, vertical_accel, accel_good) -> filtered force."""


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
        return lambda f, fg, a, ag: aided.process(f, a, fg, ag).force_n
    if config.filter_type == 'biased_qmf':
        qmf = BiasedQuadraticMeanFilter(config.biased_qmf, sample_rate_hz)
        return lambda f, fg, a, ag: qmf.process(f, fg).force_n
    if config.filter_type == 'hann_mean':
        mean = HannMovingMean(config.hann_mean, sample_rate_hz)
        return lambda f, fg, a, ag: mean.process(f, fg)
    low_pass = ButterworthLowPass(config.butterworth, sample_rate_hz)
    return lambda f, fg, a, ag: low_pass.process(f, fg)


class FrictionPipeline:
    """Streaming tire-road friction estimation and low-friction decision."""

    def __init__(self, config: PipelineConfig | None = None) -> None:
        self.config = config or PipelineConfig()
        fs = self.config.sample_rate_hz
        steering = self.config.steering
        self._steering = SteeringCompensator(steering, fs) if steering.enabled else None
        self._filter = build_force_filter(self.config.filter, fs)
        self._friction = FrictionEstimator(self.config.friction, fs)
        self._detector = ChangeDetector(self.config.detector, fs)
        window = seconds_to_samples('validity.window_s', self.config.validity.window_s, fs)
        self._coverage = SlidingWindowSum(window, 1, 'rect')

    def process(
        self,
        lateral_force_n: np.ndarray,
        lateral_accel_mps2: np.ndarray,
        vertical_accel_mps2: np.ndarray,
        speed_mps: np.ndarray,
        flags: np.ndarray | None = None,
    ) -> PipelineOutput:
        """Process one batch of equally long per-sample arrays."""
        force = as_batch('lateral_force_n', lateral_force_n)
        n = force.shape[0]
        lateral = as_batch('lateral_accel_mps2', lateral_accel_mps2, n)
        vertical = as_batch('vertical_accel_mps2', vertical_accel_mps2, n)
        speed = as_batch('speed_mps', speed_mps, n)
        unflagged = np.ones(n, bool) if flags is None else as_batch('flags', flags, n) == 0
        force_good = good_samples(force, unflagged)
        if self._steering is not None:
            compensated = self._steering.process(
                force, lateral, force_good, good_samples(lateral, unflagged)
            )
            force, force_good = compensated.force_n, compensated.good
        filtered = self._filter(force, force_good, vertical, good_samples(vertical, unflagged))
        friction = self._friction.process(filtered, force, force_good)
        validity = self.config.validity
        good_count = self._coverage.process(force_good[None, :].astype(np.float64))[0]
        moving = good_samples(speed, unflagged) & (speed >= validity.min_speed_mps)
        valid = moving & (good_count >= validity.min_coverage * self._coverage.window - 1e-9)
        detected = self._detector.process(friction.mu, valid)
        return PipelineOutput(
            filtered,
            friction.mu,
            friction.mu_sigma,
            detected.low_friction.astype(np.uint8),
            valid,
            detected.events,
        )

"""What the windowed methods ``lrt`` and ``cusum`` share (report §1.4.5): a reference level
before the change and a recent test window, tested sample by sample.

The reference theta_r = (mu_r, var_r) is the exponentially weighted mean and variance
(``reference_time_constant_s``) of the samples that precede the test window
(``test_window_s``) and follow the last change; variances are floored at ``min_sigma``^2.
A change fires only once the reference holds ``min_reference_s`` of good samples; then the
reference restarts with the samples after the detection. The test itself is the method's
(``likelihood_ratio.LikelihoodRatioTest``, ``cusum.CusumTest``). The level behind the
decision is the reference mean once established, before that the test-window mean; the
decision is that level crossing the thresholds (``DecisionCore.decide_by_level``).
Invalid samples enter no statistic and cannot fire or switch anything.
"""

from typing import NamedTuple

import numpy as np

from friction_sensing.delay_line import DelayLine
from friction_sensing.detection_core import Change, DecisionCore, DetectorOutput
from friction_sensing.detector_config import ChangeDetectorConfig
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.validation import seconds_to_samples

MIN_TEST_FILL = 0.5
"""Share of good samples the test window needs before it can fire."""


class WindowBatch(NamedTuple):
    """Per-batch arrays shared by the segments of one batch."""

    y: np.ndarray
    v: np.ndarray
    delayed: np.ndarray
    has_test: np.ndarray
    test_mean: np.ndarray
    test_variance: np.ndarray
    count: np.ndarray


class ReferenceTest:
    """A reference-against-window test across batches; subclasses give the statistic."""

    threshold: float
    """The statistic fires above this."""

    def __init__(
        self, config: ChangeDetectorConfig, sample_rate_hz: float, core: DecisionCore,
        window: int,
    ) -> None:
        self._config = config
        self._core = core
        self._window = window
        self._min_reference = seconds_to_samples(
            'change_detector.min_reference_s', config.min_reference_s, sample_rate_hz, 0
        )
        self._decorrelation = config.decorrelation_s * sample_rate_hz
        self._test = SlidingWindowSum(window, 3, 'rect')
        self._delay = DelayLine(window, (3,))
        self._reference = ExponentialSum(
            forgetting_factor(config.reference_time_constant_s, sample_rate_hz), 3
        )
        self._reference_count = 0.0
        self._skip_until = 0

    def process(self, y: np.ndarray, v: np.ndarray, channels: np.ndarray) -> DetectorOutput:
        """One batch: filtered mu ``y``, its usable samples ``v`` and their
        (count, y, y^2) ``channels``."""
        core = self._core
        n = y.shape[0]
        test = self._test.process(channels)
        delayed = self._delay.process(channels, (self._window,))[0]
        count = test[0]
        has_test = (count >= MIN_TEST_FILL * self._window) & v
        safe_count = np.maximum(count, 1.0)
        test_mean = test[1] / safe_count
        test_variance = np.maximum(test[2] / safe_count - test_mean**2, 0.0)
        ctx = WindowBatch(y, v, delayed, has_test, test_mean, test_variance, count)
        statistic = np.zeros(n)
        level = np.full(n, np.nan)
        changes: list[Change] = []
        pos = 0
        while pos < n:
            fired = self._segment(pos, ctx, statistic, level)
            if fired is None:
                break
            k, mu_before, onset = fired
            changes.append(Change(core.index + k, onset, mu_before, float(statistic[k]),
                                  self.threshold))
            self._reference.restart()
            self._reference_count = 0.0
            self._skip_until = core.index + k + 1 + self._window
            self._restart(core.index + k)
            pos = k + 1
        low, switches = core.decide_by_level(level, v)
        events = core.events(changes, switches, low, level, v)
        core.advance(n)
        return DetectorOutput(low, statistic, level, events)

    def _segment(
        self, pos: int, ctx: WindowBatch, statistic: np.ndarray, level: np.ndarray
    ) -> tuple[int, float, int] | None:
        """Evaluate samples pos.. with the current reference; stop at the first change.

        Fills ``statistic`` and ``level`` and returns (index, reference mean, absolute
        onset index) of the change, or None when the batch ends without one.
        """
        cfg = self._config
        time = self._core.index + np.arange(pos, ctx.y.shape[0])
        inputs = np.where(time >= self._skip_until, ctx.delayed[:, pos:], 0.0)
        sums = self._reference.process(inputs)
        ref_count = self._reference_count + np.cumsum(inputs[0])
        weight = np.where(sums[0] > 0.0, sums[0], 1.0)
        ref_mean = sums[1] / weight
        ref_variance = np.maximum(sums[2] / weight - ref_mean**2, cfg.min_sigma**2)
        established = ref_count >= max(self._min_reference, 1)
        has_test = ctx.has_test[pos:]
        test_mean = ctx.test_mean[pos:]
        armed, stat = self._statistic(ctx, pos, established, ref_mean, ref_variance)
        fire = armed & (stat > self.threshold)
        stop = int(np.argmax(fire)) if fire.any() else fire.shape[0] - 1
        done = slice(pos, pos + stop + 1)
        statistic[done] = stat[: stop + 1]
        current = np.where(established, ref_mean, np.where(has_test, test_mean, np.nan))
        level[done] = current[: stop + 1]
        if fire.any():
            onset = self._onset(ctx, pos, stop, time, ref_mean)
            return pos + stop, float(ref_mean[stop]), onset
        self._reference_count = float(ref_count[-1])
        self._carry(time)
        return None

    def _statistic(
        self, ctx: WindowBatch, pos: int, established: np.ndarray, ref_mean: np.ndarray,
        ref_variance: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(armed, statistic) of samples pos.. against the reference."""
        raise NotImplementedError

    def _onset(
        self, ctx: WindowBatch, pos: int, stop: int, time: np.ndarray, ref_mean: np.ndarray
    ) -> int:
        """Absolute index where the change that fired at pos + stop began."""
        raise NotImplementedError

    def _carry(self, time: np.ndarray) -> None:
        """Keep the test's state: the batch ended without a change after pos."""

    def _restart(self, index: int) -> None:
        """Restart the test's state after a change at the absolute ``index``."""

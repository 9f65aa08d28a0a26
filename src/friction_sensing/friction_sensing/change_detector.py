"""Change detection on the filtered friction coefficient (report section 1.4.5).

Likelihood-ratio test (``method = "lrt"``, eq. 1.12-1.13). With the Gaussian model of
eq. 1.12 the log-likelihood of the n samples of the recent test window, with sample mean
ybar and (MLE) variance s^2, is L(mu, var) = -n/2 ln(2 pi var) - n (s^2 + (ybar - mu)^2)
/ (2 var). The restricted parameter theta_r = (mu_r, var_r) is the reference level before
the change: exponentially weighted mean and variance (time constant
``reference_time_constant_s``) of the samples that precede the test window and follow
the last change. The unrestricted MLE is theta = (ybar, var_r) with
``variance_mode = "reference"`` (test on the level only: Lambda = n (ybar - mu_r)^2 /
var_r), or theta = (ybar, s^2) with ``variance_mode = "window"`` (level and spread).
Lambda = -2 (L(theta_r) - L(theta)) (eq. 1.13). The filtered signal is strongly
autocorrelated, so n counts effectively independent samples: good samples in the window
divided by ``decorrelation_s`` in samples. Variances are floored at ``min_sigma``^2.

CUSUM (``method = "cusum"``): two-sided cumulative sums of
(+-(y - mu_r) / sigma_r - ``cusum_drift``) per independent sample, reset at zero; a change
is declared when one exceeds ``cusum_threshold``.

Variance-weighted CUSUM (``method = "weighted_cusum"``): a sequential probability ratio
test of mu_0 = m + span / 2 against mu_1 = m - span / 2 (Gaussian, eq. 1.12) on every
sample, with the sample's own noise variance s_k^2 = (``mu_sigma_gain`` mu_sigma_k)^2
(mu_sigma: the estimate's standard error, floored at ``min_sigma``). The log-likelihood
ratio of one sample is span (m - y_k) / s_k^2, summed per independent sample (divided by
``decorrelation_s`` in samples) into the CUSUM g = max(0, g + step) (the running form of
eq. 1.13), and low friction is entered when g exceeds ``weighted_threshold`` with
m = ``mu_threshold`` + ``weighted_enter_margin``; once low, the mirrored test with
m = ``mu_threshold_off`` + ``weighted_exit_margin`` leaves it.
The entering threshold is scheduled on the speed v of each sample:
h(v) = ``weighted_threshold`` (``weighted_reference_speed_mps`` / v)^``weighted_speed_exponent``,
v limited to [``weighted_min_speed_mps``, ``weighted_max_speed_mps``]. A manoeuvre of lateral
acceleration a_y changes the wheel's slip angle as a_y / v^2 (section 2.2), a residual
that mu_sigma does not contain, so slower driving needs more evidence; and the time the
applicator leaves (L / v, Table 1.1) is shortest at speed, where a lower threshold
decides sooner; the upper speed limit keeps a floor under it, which the rough-road noise
still needs. Exponent 0 (or no speed given) is a constant threshold; a non-finite speed
counts as the minimum speed. Leaving low friction keeps the constant threshold: at
speed a lower one would make a false "high" on ice easier. The weights make the test
variance aware: the force noise falls with mu (eq. 1.1), so on a real drop the evidence
grows quickly, while on a rough stretch, where the mean falls because the variance rises
(section 1.3.2), the same low reading counts little.
Both sums restart at every switch; ``min_dwell_s`` holds as for the other methods. The
level is the exponentially weighted mean (``reference_time_constant_s``) since the last
switch.

A change fires only once the reference holds ``min_reference_s`` of good samples; then
the reference restarts with the samples after the detection. The level used for the
low-friction decision is the reference mean once it is established, before that the
test-window mean. Low friction is entered when the level drops below ``mu_threshold``
and left when it rises above ``mu_threshold_off`` (hysteresis); after a switch the
decision is held at least ``min_dwell_s``. Invalid samples are skipped: they enter no
statistic and cannot fire or switch anything.

Events: one ``ChangeEvent`` per switch of the decision (what the change detector node
publishes as ``SurfaceChangeEvent``), at the sample from which the new decision holds.
It is described by the latest change the test found since the previous switch: its
statistic and threshold, the reference level before it (``mu_before``), and its
estimated start moved back by the force filter's delay (``change_index``, the wheel
crossing). A switch without such a change (the slow reference drifting across a
threshold, or the first decision at start-up) has method ``"threshold"``, statistic 0
and the crossed mu threshold.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.delay_line import DelayLine
from friction_sensing.errors import ConfigError
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.sample_quality import as_batch, good_samples
from friction_sensing.sliding_sums import SlidingWindowSum
from friction_sensing.validation import (
    require_choice,
    require_in_range,
    require_non_negative,
    require_not_below,
    require_positive,
    seconds_to_samples,
)

METHODS = ('lrt', 'cusum', 'weighted_cusum')
VARIANCE_MODES = ('reference', 'window')
MIN_TEST_FILL = 0.5
"""Share of good samples the test window needs before it can fire."""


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
    mu_threshold: float = 0.6
    mu_threshold_off: float = 0.65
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
        on = require_in_range('change_detector.mu_threshold', self.mu_threshold, 0.0, 1.0)
        off = require_in_range('change_detector.mu_threshold_off', self.mu_threshold_off, 0.0, 1.0)
        require_not_below('change_detector.mu_threshold_off', off, 'mu_threshold', on)
        require_non_negative('change_detector.min_dwell_s', self.min_dwell_s)
        require_in_range('change_detector.weighted_enter_margin', self.weighted_enter_margin,
                         -0.5, 0.5)
        require_in_range('change_detector.weighted_exit_margin', self.weighted_exit_margin,
                         -0.5, 0.5)
        enter, leave = self.weighted_enter_mu, self.weighted_exit_mu
        if not 0.0 <= enter <= leave <= 1.0:
            raise ConfigError(
                f'change_detector: the weighted_cusum levels mu_threshold + '
                f'weighted_enter_margin = {enter:g} and mu_threshold_off + '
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

    @property
    def weighted_enter_mu(self) -> float:
        """Midpoint m of the weighted CUSUM's entering test: mu_threshold + margin."""
        return self.mu_threshold + self.weighted_enter_margin

    @property
    def weighted_exit_mu(self) -> float:
        """Midpoint m of its leaving test: mu_threshold_off + margin."""
        return self.mu_threshold_off + self.weighted_exit_margin

    def weighted_enter_threshold(self, speed_mps: np.ndarray | None) -> np.ndarray | float:
        """Entering threshold h(v) of the weighted CUSUM per sample (module docstring)."""
        if speed_mps is None or self.weighted_speed_exponent == 0.0:
            return self.weighted_threshold
        v = np.clip(np.nan_to_num(speed_mps, nan=0.0, posinf=0.0, neginf=0.0),
                    self.weighted_min_speed_mps, self.weighted_max_speed_mps)
        ratio = self.weighted_reference_speed_mps / v
        return self.weighted_threshold * ratio**self.weighted_speed_exponent


@dataclass(frozen=True)
class ChangeEvent:
    """A change of the low-friction decision and the detected change behind it."""

    index: int
    """Absolute sample index (0 = first sample processed) from which the decision holds."""
    change_index: int
    """Estimated absolute sample index where the change began (the wheel crossing): for
    the LRT the step position that explains the test-window mean (window mean moved by
    the share (k - k0) / window from the reference to the current value), for the CUSUM
    its last zero before the alarm; moved back by the force filter's delay
    (``onset_lag_samples``)."""
    mu_before: float
    mu_after: float
    statistic: float
    threshold: float
    method: str
    low_friction: bool
    """Decision from ``index`` on."""


class _Change(NamedTuple):
    """A change found by the test (not yet a decision)."""

    index: int
    onset: int
    mu_before: float
    statistic: float
    threshold: float


class DetectorOutput(NamedTuple):
    """Per-sample detector output and the changes detected in the batch."""

    low_friction: np.ndarray
    statistic: np.ndarray
    level: np.ndarray
    events: list[ChangeEvent]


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


class ChangeDetector:
    """Streaming LRT / CUSUM change detector with hysteresis decision (section 1.4.5).

    ``onset_lag_samples`` is the delay of the filter that produced mu: a change's
    estimated start (``ChangeEvent.change_index``) is moved back by it, to the sample
    where the wheel crossed the change.
    """

    def __init__(
        self, config: ChangeDetectorConfig, sample_rate_hz: float, onset_lag_samples: int = 0
    ) -> None:
        self._config = config
        self._window = seconds_to_samples(
            'change_detector.test_window_s', config.test_window_s, sample_rate_hz, 2
        )
        self._min_reference = seconds_to_samples(
            'change_detector.min_reference_s', config.min_reference_s, sample_rate_hz, 0
        )
        self._decorrelation = config.decorrelation_s * sample_rate_hz
        self._dwell = seconds_to_samples(
            'change_detector.min_dwell_s', config.min_dwell_s, sample_rate_hz, 0
        )
        self._onset_lag = max(0, int(onset_lag_samples))
        self._threshold = {
            'lrt': config.threshold,
            'cusum': config.cusum_threshold,
            'weighted_cusum': config.weighted_threshold,
        }[config.method]
        self._test = SlidingWindowSum(self._window, 3, 'rect')
        self._delay = DelayLine(self._window, (3,))
        self._reference = ExponentialSum(
            forgetting_factor(config.reference_time_constant_s, sample_rate_hz), 3
        )
        self._reference_count = 0.0
        self._skip_until = 0
        self._cusum = np.zeros(2)
        self._cusum_zero = np.full(2, -1, dtype=np.int64)
        self._weighted_sum = 0.0
        self._weighted_zero = -1
        self._low = False
        self._last_switch: int | None = None
        self._last_level = float('nan')
        self._pending: _Change | None = None
        self._index = 0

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
        if self._config.method == 'weighted_cusum':
            sigma = None if mu_sigma is None else as_batch('mu_sigma', mu_sigma, n)
            speed = None if speed_mps is None else as_batch('speed_mps', speed_mps, n)
            enter = np.broadcast_to(self._config.weighted_enter_threshold(speed), (n,))
            return self._process_weighted(y, v, channels, sigma, enter)
        test = self._test.process(channels)
        delayed = self._delay.process(channels, (self._window,))[0]
        count = test[0]
        has_test = (count >= MIN_TEST_FILL * self._window) & v
        safe_count = np.maximum(count, 1.0)
        test_mean = test[1] / safe_count
        test_variance = np.maximum(test[2] / safe_count - test_mean**2, 0.0)
        ctx = _Batch(y, v, delayed, has_test, test_mean, test_variance, count)
        statistic = np.zeros(n)
        level = np.full(n, np.nan)
        changes: list[_Change] = []
        pos = 0
        while pos < n:
            fired = self._segment(pos, ctx, statistic, level)
            if fired is None:
                break
            k, mu_before, onset = fired
            changes.append(_Change(self._index + k, onset, mu_before, float(statistic[k]),
                                   self._threshold))

            self._reference.restart()
            self._reference_count = 0.0
            self._skip_until = self._index + k + 1 + self._window
            self._cusum = np.zeros(2)
            self._cusum_zero = np.full(2, self._index + k, dtype=np.int64)
            pos = k + 1
        low, switches = self._decide(level, v)
        events = self._events(changes, switches, low, level, v)
        self._index += n
        return DetectorOutput(low, statistic, level, events)

    def _process_weighted(
        self, y: np.ndarray, v: np.ndarray, channels: np.ndarray,
        mu_sigma: np.ndarray | None, enter_threshold: np.ndarray,
    ) -> DetectorOutput:
        """Variance-weighted CUSUM decision (module docstring) on one batch."""
        cfg = self._config
        n = y.shape[0]
        sigma = np.full(n, cfg.min_sigma)
        if mu_sigma is not None:
            finite = np.isfinite(mu_sigma)
            sigma = np.maximum(np.where(finite, cfg.mu_sigma_gain * mu_sigma, np.inf), sigma)
        weight = np.where(v, cfg.weighted_span / (sigma**2 * self._decorrelation), 0.0)
        deviation = np.where(v, y, 0.0)
        steps = {
            False: weight * (cfg.weighted_enter_mu - deviation),
            True: weight * (deviation - cfg.weighted_exit_mu),
        }
        thresholds = {False: enter_threshold, True: np.full(n, cfg.weighted_threshold)}
        time = self._index + np.arange(n)
        low = np.empty(n, dtype=bool)
        statistic = np.zeros(n)
        level = np.full(n, np.nan)
        changes: list[_Change] = []
        switches: list[int] = []
        pos = 0
        switched = False  # the sample at pos is the one that has just switched
        while pos < n:
            totals = self._weighted_sum + np.cumsum(steps[self._low][pos:])
            g = totals - np.minimum(np.minimum.accumulate(totals), 0.0)
            zeros = np.where(g <= 0.0, time[pos:], -1)
            zeros = np.maximum(np.maximum.accumulate(zeros), self._weighted_zero)
            fire = (g > thresholds[self._low][pos:]) & v[pos:]
            fire[0] &= not switched
            if self._last_switch is not None:
                fire &= time[pos:] - self._last_switch >= self._dwell
            stop = int(np.argmax(fire)) if fire.any() else n - pos
            # the level up to the switch is the old surface's; the new one starts with it
            kept = slice(pos, pos + stop)
            sums = self._reference.process(channels[:, kept])
            have = sums[0] > 0.0
            level[kept] = np.where(have, sums[1] / np.where(have, sums[0], 1.0), np.nan)
            statistic[kept] = g[:stop]
            low[kept] = self._low
            if not fire.any():
                self._weighted_sum = float(g[-1])
                self._weighted_zero = int(zeros[-1])
                break
            k = pos + stop
            finite = np.flatnonzero(np.isfinite(level[pos:k]))
            before = float(level[pos + finite[-1]]) if finite.size else self._last_level
            changes.append(_Change(int(time[k]), int(zeros[stop]) + 1, before, float(g[stop]),
                                   float(thresholds[self._low][k])))
            switches.append(k)
            self._low = not self._low
            self._last_switch = int(time[k])
            self._weighted_sum = 0.0
            self._weighted_zero = int(time[k])
            self._reference.restart()
            pos, switched = k, True
        events = self._events(changes, switches, low, level, v)
        self._index += n
        return DetectorOutput(low, statistic, level, events)

    def _events(
        self,
        changes: list[_Change],
        switches: list[int],
        low: np.ndarray,
        level: np.ndarray,
        usable: np.ndarray,
    ) -> list[ChangeEvent]:
        """One event per decision switch, described by the latest change found before it
        (or, for a switch without a new change, by the level crossing itself)."""
        cfg = self._config
        timeline = sorted(
            [(c.index, 0, c) for c in changes] + [(self._index + k, 1, None) for k in switches],
            key=lambda item: (item[0], item[1]),
        )
        finite = usable & np.isfinite(level)
        last_finite = np.where(finite, np.arange(level.shape[0]), -1)
        np.maximum.accumulate(last_finite, out=last_finite)
        events: list[ChangeEvent] = []
        for index, kind, change in timeline:
            if kind == 0:
                self._pending = change
                continue
            k = index - self._index
            before = int(last_finite[k - 1]) if k > 0 else -1
            level_before = float(level[before]) if before >= 0 else self._last_level
            mu_after = float(level[k])
            if self._pending is not None:
                onset, mu_before = self._pending.onset, self._pending.mu_before
                statistic, threshold = self._pending.statistic, self._pending.threshold
                method = cfg.method
            else:
                onset = index - self._window + 1
                mu_before = level_before if np.isfinite(level_before) else mu_after
                statistic = 0.0
                threshold = cfg.mu_threshold_off if low[k] == 0 else cfg.mu_threshold
                method = 'threshold'
            self._pending = None
            events.append(
                ChangeEvent(
                    index,
                    max(0, min(index, onset - self._onset_lag)),
                    mu_before,
                    mu_after,
                    statistic,
                    threshold,
                    method,
                    bool(low[k]),
                )
            )
        if finite.any():
            self._last_level = float(level[int(last_finite[-1])])
        return events

    def _segment(
        self, pos: int, ctx: '_Batch', statistic: np.ndarray, level: np.ndarray
    ) -> tuple[int, float, int] | None:
        """Evaluate samples pos.. with the current reference; stop at the first change.

        Fills ``statistic`` and ``level`` and returns (index, reference mean, absolute
        onset index) of the change, or None when the batch ends without one.
        """
        cfg = self._config
        time = self._index + np.arange(pos, ctx.y.shape[0])
        inputs = np.where(time >= self._skip_until, ctx.delayed[:, pos:], 0.0)
        sums = self._reference.process(inputs)
        ref_count = self._reference_count + np.cumsum(inputs[0])
        weight = np.where(sums[0] > 0.0, sums[0], 1.0)
        ref_mean = sums[1] / weight
        ref_variance = np.maximum(sums[2] / weight - ref_mean**2, cfg.min_sigma**2)
        established = ref_count >= max(self._min_reference, 1)
        has_test = ctx.has_test[pos:]
        test_mean = ctx.test_mean[pos:]
        if cfg.method == 'lrt':
            armed = established & has_test
            stat = self._likelihood_ratio(
                ctx.count[pos:], test_mean, ctx.test_variance[pos:], ref_mean, ref_variance
            )
            stat = np.where(armed, stat, 0.0)
            cusum = None
        else:
            armed = established & ctx.v[pos:]
            with np.errstate(over='ignore', invalid='ignore'):
                deviation = (ctx.y[pos:] - ref_mean) / np.sqrt(ref_variance)
            deviation = np.nan_to_num(deviation, nan=0.0, posinf=1e300, neginf=-1e300)
            cusum = self._cusum_sums(np.where(armed, deviation, 0.0), armed)
            stat = cusum.max(axis=0)
        fire = armed & (stat > self._threshold)
        stop = int(np.argmax(fire)) if fire.any() else fire.shape[0] - 1
        done = slice(pos, pos + stop + 1)
        statistic[done] = stat[: stop + 1]
        current = np.where(established, ref_mean, np.where(has_test, test_mean, np.nan))
        level[done] = current[: stop + 1]
        zeros = None
        if cusum is not None:
            zeros = np.where(cusum[:, : stop + 1] <= 0.0, time[None, : stop + 1], -1)
            zeros = np.maximum(np.maximum.accumulate(zeros, axis=1), self._cusum_zero[:, None])
        if fire.any():
            if zeros is None:
                # a step at k0 inside the window moves the window mean by the share
                # (k - k0) / window of the way from the reference to the current value
                shift = ctx.y[pos + stop] - ref_mean[stop]
                moved = test_mean[stop] - ref_mean[stop]
                share = float(np.clip(moved / shift, 0.0, 1.0)) if shift != 0 else 1.0
                onset = int(time[stop]) - round(share * self._window) + 1
            else:
                onset = int(zeros[int(np.argmax(cusum[:, stop])), stop]) + 1
            return pos + stop, float(ref_mean[stop]), onset
        self._reference_count = float(ref_count[-1])
        if cusum is not None and zeros is not None:
            self._cusum = cusum[:, -1].copy()
            self._cusum_zero = zeros[:, -1].copy()
        return None

    def _cusum_sums(self, deviation: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Upper and lower CUSUM g = max(0, g + step) per sample, in closed form:
        g[n] = S[n] - min(0, min_k<=n S[k]) with S the running sum of steps from g."""
        drift = self._config.cusum_drift
        steps = np.stack((deviation - drift, -deviation - drift)) / self._decorrelation
        steps = np.where(active, steps, 0.0)
        totals = self._cusum[:, None] + np.cumsum(steps, axis=1)
        return totals - np.minimum(np.minimum.accumulate(totals, axis=1), 0.0)

    def _decide(self, level: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, list[int]]:
        """Low-friction decision with hysteresis and minimum dwell, and the batch
        positions where it switched."""
        cfg = self._config
        n = level.shape[0]
        low = np.empty(n, dtype=bool)
        usable = valid & np.isfinite(level)
        time = self._index + np.arange(n)
        switches: list[int] = []
        pos = 0
        while pos < n:
            if self._low:
                wanted = level[pos:] > cfg.mu_threshold_off
            else:
                wanted = level[pos:] < cfg.mu_threshold
            switch = wanted & usable[pos:]
            if self._last_switch is not None:
                switch &= time[pos:] - self._last_switch >= self._dwell
            if not switch.any():
                low[pos:] = self._low
                break
            k = pos + int(np.argmax(switch))
            low[pos:k] = self._low
            self._low = not self._low
            self._last_switch = int(time[k])
            low[k] = self._low
            switches.append(k)
            pos = k + 1
        return low, switches

    def _likelihood_ratio(
        self,
        count: np.ndarray,
        mean: np.ndarray,
        variance: np.ndarray,
        ref_mean: np.ndarray,
        ref_variance: np.ndarray,
    ) -> np.ndarray:
        """Lambda of eq. 1.13 per sample."""
        effective = count / self._decorrelation
        if self._config.variance_mode == 'window':
            free_variance = np.maximum(variance, self._config.min_sigma**2)
        else:
            free_variance = ref_variance
        restricted = gaussian_log_likelihood(effective, mean, variance, ref_mean, ref_variance)
        free = gaussian_log_likelihood(effective, mean, variance, mean, free_variance)
        return -2.0 * (restricted - free)


class _Batch(NamedTuple):
    """Per-batch arrays shared by the detector's segments."""

    y: np.ndarray
    v: np.ndarray
    delayed: np.ndarray
    has_test: np.ndarray
    test_mean: np.ndarray
    test_variance: np.ndarray
    count: np.ndarray

"""Variance-weighted CUSUM (``method = "weighted_cusum"``, the default): the running form of
the likelihood-ratio test of report eq. 1.12-1.13 on every sample of the filtered mu.

It tests mu_0 = m + span / 2 against mu_1 = m - span / 2 (Gaussian, eq. 1.12) with the
sample's own noise variance s_k^2 = (``mu_sigma_gain`` mu_sigma_k)^2, floored at
``min_sigma``^2: one sample's log-likelihood ratio span (m - y_k) / s_k^2, per independent
sample (divided by ``decorrelation_s`` in samples), is summed into g = max(0, g + step).
Low friction is entered when g exceeds h(v) (``ChangeDetectorConfig.weighted_enter_threshold``,
scheduled on the speed) with m = ``mu_on_below`` + ``weighted_enter_margin``; once low, the
mirrored test with m = ``mu_off_at`` + ``weighted_exit_margin`` and the constant
``weighted_threshold`` leaves it. The sum restarts at every switch, and ``min_dwell_s`` holds
between switches. The level is the exponential mean (``reference_time_constant_s``) since
the last switch. With ``adaptive_noise_window_s`` > 0, the entering test's s_k is
multiplied by the online noise weight of ``noise_weight`` (never below 1), estimated while
the decision is high; the leaving test keeps the configured weight.
"""

import numpy as np

from friction_sensing.detection_core import Change, DecisionCore, DetectorOutput
from friction_sensing.detector_config import ChangeDetectorConfig
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.noise_weight import NoiseWeight


class WeightedCusumDetector:
    """The weighted CUSUM's sums across batches; it switches ``core``'s decision."""

    def __init__(
        self, config: ChangeDetectorConfig, sample_rate_hz: float, core: DecisionCore
    ) -> None:
        self._config = config
        self._core = core
        self._decorrelation = config.decorrelation_s * sample_rate_hz
        self._reference = ExponentialSum(
            forgetting_factor(config.reference_time_constant_s, sample_rate_hz), 3
        )
        self._noise = (NoiseWeight(config, sample_rate_hz)
                       if config.adaptive_noise_window_s > 0.0 else None)
        self._sum = 0.0
        self._zero = -1

    def process(
        self, y: np.ndarray, v: np.ndarray, channels: np.ndarray,
        mu_sigma: np.ndarray | None, enter_threshold: np.ndarray,
    ) -> DetectorOutput:
        """One batch: filtered mu ``y``, its usable samples ``v``, the (count, y, y^2)
        ``channels`` of the level, the estimate's standard error and h(v) per sample."""
        cfg = self._config
        core = self._core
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
        time = core.index + np.arange(n)
        low = np.empty(n, dtype=bool)
        statistic = np.zeros(n)
        level = np.full(n, np.nan)
        changes: list[Change] = []
        switches: list[int] = []
        pos = 0
        switched = False  # the sample at pos is the one that has just switched
        while pos < n:
            step = steps[core.low][pos:]
            weighing = self._noise is not None and not core.low
            if weighing:
                step = step / self._noise_factors(y, v, sigma, channels, time, pos) ** 2
            totals = self._sum + np.cumsum(step)
            g = totals - np.minimum(np.minimum.accumulate(totals), 0.0)
            zeros = np.where(g <= 0.0, time[pos:], -1)
            zeros = np.maximum(np.maximum.accumulate(zeros), self._zero)
            fire = (g > thresholds[core.low][pos:]) & v[pos:]
            fire[0] &= not switched
            fire &= core.dwell_over(time[pos:])
            stop = int(np.argmax(fire)) if fire.any() else n - pos
            # the level up to the switch is the old surface's; the new one starts with it
            kept = slice(pos, pos + stop)
            sums = self._reference.process(channels[:, kept])
            have = sums[0] > 0.0
            level[kept] = np.where(have, sums[1] / np.where(have, sums[0], 1.0), np.nan)
            statistic[kept] = g[:stop]
            low[kept] = core.low
            if weighing:
                self._noise.commit(stop)
            if not fire.any():
                self._sum = float(g[-1])
                self._zero = int(zeros[-1])
                break
            k = pos + stop
            finite = np.flatnonzero(np.isfinite(level[pos:k]))
            before = float(level[pos + finite[-1]]) if finite.size else core.last_level
            changes.append(Change(int(time[k]), int(zeros[stop]) + 1, before, float(g[stop]),
                                  float(thresholds[core.low][k])))
            switches.append(k)
            core.switch(int(time[k]))
            self._sum = 0.0
            self._zero = int(time[k])
            self._reference.restart()
            pos, switched = k, True
        events = core.events(changes, switches, low, level, v)
        core.advance(n)
        return DetectorOutput(low, statistic, level, events)

    def _noise_factors(
        self, y: np.ndarray, v: np.ndarray, sigma: np.ndarray, channels: np.ndarray,
        time: np.ndarray, pos: int,
    ) -> np.ndarray:
        """The online noise weight's factors on s_k from ``pos`` to the end of the batch,
        on the level the reference would give if the decision held (state unchanged)."""
        start = self._reference.state
        sums = self._reference.process(channels[:, pos:])
        self._reference.state = start
        have = sums[0] > 0.0
        level = np.where(have, sums[1] / np.where(have, sums[0], 1.0), np.nan)
        return self._noise.factors(y[pos:], v[pos:], sigma[pos:], level, time[pos:],
                                   self._core.last_switch)

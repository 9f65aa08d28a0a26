"""What every change-detector method shares (report §1.4.5): the low-friction decision with
hysteresis and minimum dwell, and the events that describe its switches.

A method finds changes (``Change``) and, for ``lrt`` and ``cusum``, leaves the decision to
the level crossing the thresholds (``DecisionCore.decide_by_level``); ``weighted_cusum``
switches the decision itself. Either way ``DecisionCore.events`` turns the switches into
one ``ChangeEvent`` each, described by the latest change found before it.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from friction_sensing.detector_config import ChangeDetectorConfig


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


class Change(NamedTuple):
    """A change found by a method's test (not yet a decision)."""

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


class DecisionCore:
    """The decision's state across batches, and the events of its switches.

    ``window`` (samples) places the start of a switch without a detected change;
    ``onset_lag`` (samples, the force filter's delay) moves every estimated start back.
    ``index`` is the absolute index of the batch being processed; ``advance`` moves it on.
    """

    def __init__(
        self, config: ChangeDetectorConfig, window: int, dwell: int, onset_lag: int
    ) -> None:
        self._config = config
        self._window = window
        self._dwell = dwell
        self._onset_lag = onset_lag
        self.low = False
        self.last_switch: int | None = None
        self._last_level = float('nan')
        self._pending: Change | None = None
        self.index = 0

    @property
    def last_level(self) -> float:
        """The newest usable level of the batches before this one (NaN before any)."""
        return self._last_level

    def dwell_over(self, time: np.ndarray) -> np.ndarray | bool:
        """Whether the minimum dwell since the last switch is over at the absolute ``time``."""
        if self.last_switch is None:
            return True
        return time - self.last_switch >= self._dwell

    def switch(self, time: int) -> None:
        """Flip the decision at the absolute sample ``time``."""
        self.low = not self.low
        self.last_switch = time

    def advance(self, n: int) -> None:
        self.index += n

    def decide_by_level(
        self, level: np.ndarray, valid: np.ndarray
    ) -> tuple[np.ndarray, list[int]]:
        """Low-friction decision with hysteresis and minimum dwell, and the batch
        positions where it switched."""
        cfg = self._config
        n = level.shape[0]
        low = np.empty(n, dtype=bool)
        usable = valid & np.isfinite(level)
        time = self.index + np.arange(n)
        switches: list[int] = []
        pos = 0
        while pos < n:
            if self.low:
                wanted = level[pos:] > cfg.mu_off_at
            else:
                wanted = level[pos:] < cfg.mu_on_below
            switch = wanted & usable[pos:] & self.dwell_over(time[pos:])
            if not switch.any():
                low[pos:] = self.low
                break
            k = pos + int(np.argmax(switch))
            low[pos:k] = self.low
            self.switch(int(time[k]))
            low[k] = self.low
            switches.append(k)
            pos = k + 1
        return low, switches

    def events(
        self,
        changes: list[Change],
        switches: list[int],
        low: np.ndarray,
        level: np.ndarray,
        usable: np.ndarray,
    ) -> list[ChangeEvent]:
        """One event per decision switch, described by the latest change found before it
        (or, for a switch without a new change, by the level crossing itself)."""
        cfg = self._config
        timeline = sorted(
            [(c.index, 0, c) for c in changes] + [(self.index + k, 1, None) for k in switches],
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
            k = index - self.index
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
                threshold = cfg.mu_off_at if low[k] == 0 else cfg.mu_on_below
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

"""The low-friction decision as stamped state (report §1.4.5, §3.2).

What change_detector_node publishes at a fixed rate: *unknown* until the detector has
seen ``settle_s`` of valid estimates since it started, was rebuilt (a parameter change)
or its input stream restarted, then *low* or *high* as the detector decides, with the
sample where the wheel crossed the change behind it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from snowplow_runtime.friction_decision import FrictionDecision as Decision


@dataclass(frozen=True)
class DecisionSnapshot:
    """The current decision; sequences are the stream's raw sample numbers."""

    decision: Decision
    reason: str
    """Why the decision is unknown; empty otherwise."""
    sequence: int | None
    """Newest sample decided on (None before the first estimate)."""
    change_sequence: int | None
    """Where the wheel crossed the change behind the decision."""
    mu_level: float


class DecisionTracker:
    """Turns the detector's per-sample decision and events into the stamped state."""

    def __init__(self, settle_samples: int) -> None:
        if settle_samples < 0:
            raise ValueError('settle_samples must be >= 0')
        self._settle = settle_samples
        self.restart('no estimate yet')

    def restart(self, reason: str) -> None:
        """Forget the decision: unknown, for `reason`, until the stream settles again."""
        self._reason = reason
        self._valid_seen = 0
        self._decision = Decision.UNKNOWN
        self._sequence: int | None = None
        self._change: int | None = None
        self._mu_level = float('nan')

    @property
    def snapshot(self) -> DecisionSnapshot:
        reason = ''
        if self._decision is Decision.UNKNOWN:
            reason = self._reason if self._sequence is None else \
                f'{self._reason}: settling, {self._valid_seen} of {self._settle} valid samples'
        return DecisionSnapshot(self._decision, reason, self._sequence, self._change,
                                self._mu_level)

    def update(self, first_sequence: int, low_friction: np.ndarray, valid: np.ndarray,
               mu: np.ndarray, changes: Sequence[int]) -> bool:
        """Add one batch; `changes` are the crossing sequences of its decision switches.
        Returns whether the published decision changed."""
        count = int(low_friction.shape[0])
        if count == 0:
            return False
        before = self._decision
        self._sequence = first_sequence + count - 1
        if changes:
            self._change = int(changes[-1])
        good = np.flatnonzero(valid)
        if good.size:
            self._mu_level = float(mu[good[-1]])
        if self._decision is Decision.UNKNOWN:
            self._valid_seen += int(good.size)
            if self._valid_seen < self._settle:
                return False
            if self._change is None:
                self._change = self._sequence
        self._decision = Decision.LOW if low_friction[-1] else Decision.HIGH
        return self._decision is not before

"""Hold a recorded stream back until its subscribers are really listening.

A publisher sees a subscriber as matched before that subscriber has matched the
publisher back; volatile samples sent in between are lost. The gate opens once enough
subscribers have been matched continuously for `settle_s`.
"""

from __future__ import annotations

from collections.abc import Callable
import time

DISCOVERY_SETTLE_S = 0.5
"""s a subscriber must stay matched before data flows: discovery is two-sided."""


class SubscriberGate:
    """Opens when `count()` >= `minimum` has held for `settle_s` seconds."""

    def __init__(self, count: Callable[[], int], minimum: int,
                 settle_s: float = DISCOVERY_SETTLE_S,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._count = count
        self._minimum = minimum
        self._settle_s = settle_s
        self._clock = clock
        self._matched_at: float | None = None

    def is_open(self) -> bool:
        if self._minimum <= 0:
            return True
        if self._count() < self._minimum:
            self._matched_at = None
            return False
        if self._matched_at is None:
            self._matched_at = self._clock()
        return self._clock() - self._matched_at >= self._settle_s

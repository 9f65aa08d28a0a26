"""Freshness of the last RoadWatch reading (report §3.1, §3.2).

The applicator decision of report §3.2 must not act on a pavement temperature that has
stopped arriving; a reading older than ``timeout_s`` is invalid.
A counter of bad frames, which only grows, is reported by how much it grew recently
(``RecentGrowth``), so a burst of corrupt frames shows and then clears.
"""

from collections import deque
import math

from .errors import ConfigError


class FreshnessTracker:
    """Tracks the newest receive time and answers "is the last reading still valid?".

    Times are seconds on one monotonic clock. A reading whose age exceeds ``timeout_s`` is
    stale; an age of exactly ``timeout_s`` is still fresh. Out-of-order stamps never move
    the newest time backwards, and a clock reading before it gives a silence of 0.
    """

    def __init__(self, timeout_s: float) -> None:
        if isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float)) \
                or not math.isfinite(timeout_s) or timeout_s <= 0.0:
            raise ConfigError(f"timeout_s must be a finite number > 0, got {timeout_s!r}")
        self.timeout_s = float(timeout_s)
        self._last_time_s: float | None = None

    @property
    def last_time_s(self) -> float | None:
        """Receive time of the newest reading, or ``None`` before the first one."""
        return self._last_time_s

    def update(self, receive_time_s: float) -> None:
        """Record a reading received at ``receive_time_s``."""
        if self._last_time_s is None or receive_time_s > self._last_time_s:
            self._last_time_s = float(receive_time_s)

    def reset(self) -> None:
        """Forget every reading (e.g. after the sensor configuration changed)."""
        self._last_time_s = None

    def silence_s(self, now_s: float) -> float:
        """Seconds since the newest reading; ``inf`` if none was ever received."""
        if self._last_time_s is None:
            return math.inf
        return max(0.0, now_s - self._last_time_s)

    def is_fresh(self, now_s: float) -> bool:
        """True if a reading arrived no more than ``timeout_s`` before ``now_s``."""
        return self.silence_s(now_s) <= self.timeout_s


class RecentGrowth:
    """How much a cumulative counter grew over the last ``window_s`` seconds."""

    def __init__(self, window_s: float) -> None:
        if not window_s > 0.0:
            raise ConfigError(f"window_s must be > 0, got {window_s!r}")
        self.window_s = float(window_s)
        self._samples: deque[tuple[float, int]] = deque()

    def update(self, now_s: float, total: int) -> int:
        """Record the counter's ``total`` at ``now_s``; its growth within the window.

        The baseline is the newest sample at or before the window's start, so growth
        between two samples is counted until the later one leaves the window.
        """
        self._samples.append((now_s, total))
        start = now_s - self.window_s
        while len(self._samples) > 1 and self._samples[1][0] <= start:
            self._samples.popleft()
        return total - self._samples[0][1]

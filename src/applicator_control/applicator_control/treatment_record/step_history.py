"""Stamped inputs that hold their value until the next one, looked up by sample time."""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar('T')


@dataclass(frozen=True)
class Held(Generic[T]):
    """The value in effect at a time, and how old it was then."""

    value: T
    age_s: float


class StepHistory(Generic[T]):
    """Values stamped in (mostly) increasing time; `at(t)` is the newest one at or before t.

    Lookups for increasing times are O(1) through a cursor; `prune` drops what is older
    than the value in effect at a time no later lookup will go back before.
    """

    def __init__(self) -> None:
        self._times: list[float] = []
        self._values: list[T] = []
        self._cursor = 0

    def add(self, t: float, value: T) -> None:
        """Add a value from time t on (a late one is put in its place)."""
        if not self._times or t >= self._times[-1]:
            self._times.append(t)
            self._values.append(value)
        else:
            i = bisect_right(self._times, t)
            self._times.insert(i, t)
            self._values.insert(i, value)
            self._cursor = 0

    def at(self, t: float) -> Held[T] | None:
        """The value in effect at t (None before the first one)."""
        times, i = self._times, self._cursor
        n = len(times)
        if not (i < n and times[i] <= t and (i + 1 == n or t < times[i + 1])):
            i = bisect_right(times, t) - 1
            if i < 0:
                return None
            self._cursor = i
        return Held(self._values[i], t - times[i])

    def prune(self, before: float) -> None:
        """Forget values superseded before `before`."""
        i = bisect_right(self._times, before) - 1
        if i > 0:
            del self._times[:i]
            del self._values[:i]
            self._cursor = 0

"""What the vehicle bus says now: each signal's last value, its age, and the bus health.

Fed with `FrameResult`s and their receive times (monotonic s). A signal is usable only
while its last frame carried a valid value and is no older than the signal's timeout;
otherwise `reading` names why not (not available, error, out of range, stale, no data,
bus off). A bus-off error frame invalidates every signal at once; the next decoded frame
(or a controller restart) ends the bus-off state.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
import math

from daq_driver.j1939_decoding import FrameKind, FrameResult, SignalStatus

STALE = 'stale'
NO_DATA = 'no data'
BUS_OFF = 'bus off'


@dataclass(frozen=True)
class Reading:
    """A signal as a consumer may use it: `value` is None unless `state` is 'ok'."""

    value: float | None
    state: str
    age_s: float                 # since the signal's last frame (inf: never received)
    source_address: int | None


@dataclass
class _Latest:
    value: float | None = None
    status: SignalStatus | None = None
    time_s: float = -math.inf
    source_address: int | None = None


class VehicleBusState:
    """Latest signals with per-signal timeouts, and counters of every frame outcome."""

    def __init__(self, timeouts_s: Mapping[str, float]) -> None:
        for name, timeout in timeouts_s.items():
            if not (math.isfinite(timeout) and timeout > 0.0):
                raise ValueError(f'{name}: timeout must be a finite number > 0, got {timeout}')
        self.timeouts_s = dict(timeouts_s)
        self._latest = {name: _Latest() for name in timeouts_s}
        self.frames: Counter[FrameKind] = Counter()
        self.signal_statuses: Counter[tuple[str, SignalStatus]] = Counter()
        self.bus_off = False
        self.bus_off_count = 0

    def update(self, result: FrameResult, now_s: float) -> None:
        """Take in one frame received at `now_s`."""
        self.frames[result.kind] += 1
        if result.kind is FrameKind.BUS_ERROR:
            if result.bus_off:
                self.bus_off = True
                self.bus_off_count += 1
                for latest in self._latest.values():
                    latest.value, latest.status = None, None
            elif result.restarted:
                self.bus_off = False
            return
        if result.kind is not FrameKind.DECODED:
            return
        self.bus_off = False
        for name, signal in result.signals.items():
            self.signal_statuses[(name, signal.status)] += 1
            latest = self._latest.get(name)
            if latest is not None:
                latest.value, latest.status = signal.value, signal.status
                latest.time_s, latest.source_address = now_s, result.source_address

    def reading(self, name: str, now_s: float) -> Reading:
        """The signal `name` as of `now_s`."""
        latest = self._latest[name]
        age = max(0.0, now_s - latest.time_s)
        if self.bus_off:
            return Reading(None, BUS_OFF, age, latest.source_address)
        if latest.status is None:
            return Reading(None, NO_DATA, age, latest.source_address)
        if latest.status is not SignalStatus.OK:
            return Reading(None, latest.status.value, age, latest.source_address)
        if age > self.timeouts_s[name]:
            return Reading(None, STALE, age, latest.source_address)
        return Reading(latest.value, 'ok', age, latest.source_address)

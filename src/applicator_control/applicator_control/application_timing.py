"""Command timing so that material lands where the friction wheel measured (report §1.2.1).

The friction wheel is ``L`` metres ahead of the spreader, so after the wheel crosses a surface
change the processor has ``L / V`` seconds before the spreader reaches it (Table 1.1). The
scheduler works in road coordinates: an odometer integrates the measured speed (trapezoid rule),
the road position of a change is the odometer reading when the wheel crossed it, and the command
is released as soon as the spreader, ``response_s`` later, will be over that position. Speed
changes between the crossing and the spreader's arrival are therefore followed sample by sample;
only the last ``response_s`` is extrapolated at the latest speed.

An edge is late when even a command sent at once would take effect after the spreader has passed
the change (a high speed, or a long detector delay). It is then released at once, and the
untreated length of low-friction road (start edge) or the extra treated length (end edge) is
reported and summed.
"""

from __future__ import annotations

import bisect
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
import math

from applicator_control.errors import ConfigurationError, InvalidInputError
from snowplow_runtime.units import mph_to_mps

TABLE_1_1_SPEEDS_MPH = (20.0, 30.0, 40.0, 50.0)
"""Truck speeds of report Table 1.1."""

_RELEASE_TOLERANCE_M = 1e-9
"""Slack on the release test so a timer armed by next_release_time() fires the command."""


def available_processing_time_s(wheel_to_spreader_m: float, speed_mps: float) -> float:
    """Time from the wheel crossing a change to the spreader reaching it, ``L / V`` (§1.2.1)."""
    if not wheel_to_spreader_m > 0.0 or not speed_mps > 0.0:
        raise InvalidInputError('wheel-to-spreader distance and speed must be > 0')
    return wheel_to_spreader_m / speed_mps


def table_1_1(
    wheel_to_spreader_m: float = 6.0, speeds_mph: Sequence[float] = TABLE_1_1_SPEEDS_MPH
) -> list[tuple[float, int]]:
    """Table 1.1: (speed in mph, available time in ms rounded half up to a whole ms)."""
    rows: list[tuple[float, int]] = []
    for speed in speeds_mph:
        available_ms = 1000.0 * available_processing_time_s(wheel_to_spreader_m, mph_to_mps(speed))
        rows.append((speed, math.floor(available_ms + 0.5)))
    return rows


class Odometer:
    """Distance travelled since the first speed sample, by the trapezoid rule.

    Between samples the speed is linear, so :meth:`distance_at` is exact for piecewise-linear
    speed; after the last sample the last speed is held. Samples older than ``history_s``
    before the newest one are dropped (amortised O(1) per sample).
    """

    def __init__(self, history_s: float = 30.0) -> None:
        if not history_s > 0.0:
            raise ConfigurationError('history_s must be > 0')
        self._history_s = history_s
        self._times: list[float] = []
        self._distances: list[float] = []
        self._speeds: list[float] = []

    @property
    def speed_mps(self) -> float:
        """Latest speed sample."""
        self._require_samples()
        return self._speeds[-1]

    def add(self, t: float, speed_mps: float) -> None:
        """Add a speed sample; NaN, negative speeds and earlier times are rejected."""
        if not (math.isfinite(t) and math.isfinite(speed_mps) and speed_mps >= 0.0):
            raise InvalidInputError(f'bad speed sample t={t}, v={speed_mps}')
        if self._times and t < self._times[-1]:
            raise InvalidInputError(f'speed sample time {t} is before {self._times[-1]}')
        distance = 0.0
        if self._times:
            step = t - self._times[-1]
            distance = self._distances[-1] + 0.5 * (self._speeds[-1] + speed_mps) * step
        self._times.append(t)
        self._distances.append(distance)
        self._speeds.append(speed_mps)
        # keep the newest sample older than the horizon: it bounds the first kept segment
        stale = bisect.bisect_left(self._times, t - self._history_s) - 1
        if stale > len(self._times) // 2:
            for samples in (self._times, self._distances, self._speeds):
                del samples[:stale]

    def distance_at(self, t: float) -> float:
        """Odometer reading at time ``t`` (m); ``t`` must not precede the kept history."""
        self._require_samples()
        if t >= self._times[-1]:
            return self._distances[-1] + self._speeds[-1] * (t - self._times[-1])
        if t < self._times[0]:
            raise InvalidInputError(f'time {t} is before the odometer history ({self._times[0]})')
        i = bisect.bisect_right(self._times, t) - 1
        dt = t - self._times[i]
        span = self._times[i + 1] - self._times[i]
        slope = (self._speeds[i + 1] - self._speeds[i]) / span
        return self._distances[i] + self._speeds[i] * dt + 0.5 * slope * dt * dt

    def _require_samples(self) -> None:
        if not self._times:
            raise InvalidInputError('no speed sample yet')


@dataclass(frozen=True)
class TimingConfig:
    """Geometry and actuator lag; 6.0 m reproduces Table 1.1."""

    wheel_to_spreader_m: float = 6.0
    response_s: float = 0.1
    history_s: float = 30.0

    def __post_init__(self) -> None:
        if not self.wheel_to_spreader_m > 0.0:
            raise ConfigurationError('wheel_to_spreader_m must be > 0')
        if not self.response_s >= 0.0:
            raise ConfigurationError('response_s must be >= 0')


@dataclass(frozen=True)
class PlannedEdge:
    """A surface change accepted by the scheduler.

    ``missed_m`` (start edges) is provisional until the spot's end edge arrives: the
    cumulative counter then caps it at the spot length.
    """

    on: bool
    road_position_m: float
    effect_position_m: float
    late: bool
    missed_m: float
    overrun_m: float


@dataclass(frozen=True)
class CommandEdge:
    """A command to send now; it takes effect at the applicator at ``effect_time``."""

    on: bool
    release_time: float
    effect_time: float
    road_position_m: float
    late: bool
    missed_m: float
    overrun_m: float


@dataclass(frozen=True)
class _Pending:
    edge: PlannedEdge
    target_odometer_m: float


class ApplicationScheduler:
    """Turns wheel-side low-friction edges into spreader-side command edges."""

    def __init__(self, config: TimingConfig | None = None) -> None:
        self._config = config if config is not None else TimingConfig()
        self._odometer = Odometer(self._config.history_s)
        self._pending: deque[_Pending] = deque()
        self._spot_open = False
        self._spot_start_m = 0.0
        self._spot_on_m = 0.0
        self._provisional_missed_m = 0.0
        self._last_road_m = -math.inf
        self._last_crossed = -math.inf
        self._missed_m = 0.0
        self._overrun_m = 0.0

    @property
    def config(self) -> TimingConfig:
        return self._config

    @property
    def cumulative_missed_m(self) -> float:
        """Low-friction road length left untreated because edges were late (m)."""
        return self._missed_m

    @property
    def cumulative_overrun_m(self) -> float:
        """Road length treated beyond the low-friction spots because edges were late (m)."""
        return self._overrun_m

    @property
    def pending(self) -> int:
        return len(self._pending)

    def add_speed(self, t: float, speed_mps: float) -> None:
        """Feed a vehicle speed sample (m/s)."""
        self._odometer.add(t, speed_mps)

    def submit_edge(
        self, low_friction: bool, decision_time: float, wheel_time: float | None = None
    ) -> PlannedEdge:
        """Accept a start (True) or end (False) of low friction decided at ``decision_time``.

        ``wheel_time`` is when the wheel actually crossed the change (the detector's estimate);
        without it the decision time is used and the detector delay is lost.
        """
        if low_friction == self._spot_open:
            raise InvalidInputError('low-friction start and end edges must alternate')
        crossed = decision_time if wheel_time is None else wheel_time
        if crossed > decision_time:
            raise InvalidInputError('the wheel cannot cross a change after it was decided')
        if crossed < self._last_crossed:
            raise InvalidInputError('edges must arrive in road order')
        cfg = self._config
        # A crossing at or after the previous one is not behind it on the road, even when
        # the odometer now reads less there: the previous reading was extrapolated at the
        # speed of the time, or differs from this one by rounding.
        road = max(self._odometer.distance_at(crossed), self._last_road_m)
        earliest = self._odometer.distance_at(decision_time + cfg.response_s) - (
            cfg.wheel_to_spreader_m
        )
        late = road < earliest
        effect = earliest if late else road
        lag = effect - road
        edge = PlannedEdge(
            on=low_friction,
            road_position_m=road,
            effect_position_m=effect,
            late=late,
            missed_m=lag if low_friction else 0.0,
            overrun_m=0.0 if low_friction else lag,
        )
        target = -math.inf if late else road + cfg.wheel_to_spreader_m
        self._pending.append(_Pending(edge, target))
        self._account(edge)
        self._spot_open = low_friction
        self._last_road_m = road
        self._last_crossed = crossed
        return edge

    def cancel_pending(self) -> None:
        """Drop the edges not yet released and close any open spot (the applicator was
        stopped at once); the odometer is kept."""
        self._pending.clear()
        self._spot_open = False

    def poll(self, t: float) -> list[CommandEdge]:
        """Commands to send at time ``t``, in road order (send them in this order)."""
        response = self._config.response_s
        reach = self._odometer.distance_at(t + response) if self._pending else 0.0
        due: list[CommandEdge] = []
        while self._pending and self._pending[0].target_odometer_m <= reach + _RELEASE_TOLERANCE_M:
            edge = self._pending.popleft().edge
            due.append(
                CommandEdge(
                    on=edge.on,
                    release_time=t,
                    effect_time=t + response,
                    road_position_m=edge.road_position_m,
                    late=edge.late,
                    missed_m=edge.missed_m,
                    overrun_m=edge.overrun_m,
                )
            )
        return due

    def next_release_time(self, t: float) -> float | None:
        """Predicted release time of the next pending command at the current speed.

        None when nothing is pending or the truck is stopped.
        """
        if not self._pending:
            return None
        remaining = self._pending[0].target_odometer_m - self._odometer.distance_at(
            t + self._config.response_s
        )
        if remaining <= 0.0:
            return t
        speed = self._odometer.speed_mps
        return t + remaining / speed if speed > 0.0 else None

    def _account(self, edge: PlannedEdge) -> None:
        """Update the missed/overrun counters; a spot is settled when its end edge arrives."""
        if edge.on:
            self._spot_start_m = edge.road_position_m
            self._spot_on_m = edge.effect_position_m
            self._provisional_missed_m = edge.missed_m
            self._missed_m += edge.missed_m
            return
        spot_end, off = edge.road_position_m, edge.effect_position_m
        overlap = max(0.0, min(spot_end, off) - max(self._spot_start_m, self._spot_on_m))
        missed = (spot_end - self._spot_start_m) - overlap
        self._missed_m += missed - self._provisional_missed_m
        self._overrun_m += (off - self._spot_on_m) - overlap

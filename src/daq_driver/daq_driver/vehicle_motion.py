"""Streaming truck kinematics: speed, position and lane-change lateral acceleration.

Speed follows the scenario's base profile plus accelerate/brake manoeuvres (§2.3.1);
position is its trapezoidal integral. Events triggered by distance start at the first
sample whose position reaches the trigger, so their start sample (and everything after)
does not depend on how the stream is cut into batches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from daq_driver.scenario_model import LaneChange, Scenario, SpeedChange, Trigger


@dataclass(frozen=True)
class MotionBatch:
    """Kinematics of one batch of samples."""

    speed_mps: np.ndarray
    position_m: np.ndarray
    lane_change_accel_mps2: np.ndarray


@dataclass
class _Pending:
    """Next occurrence of a triggered event."""

    event: LaneChange | SpeedChange
    occurrence: int = 0

    @property
    def trigger(self) -> Trigger:
        return self.event.trigger


@dataclass(frozen=True)
class _Active:
    """A started event: its start sample and (speed changes) the speed step it makes."""

    event: LaneChange | SpeedChange
    start_index: int
    end_index: int | None
    delta_v: float = 0.0


def lane_change_accel(tau_s: np.ndarray, event: LaneChange) -> np.ndarray:
    """Lateral acceleration of a smooth lane change: 2*pi*W/T^2 * sin(2*pi*tau/T)."""
    period = event.duration_s
    inside = (tau_s >= 0) & (tau_s < period)
    amplitude = 2.0 * np.pi * event.offset_m / period**2
    return np.where(inside, amplitude * np.sin(2.0 * np.pi * tau_s / period), 0.0)


def speed_change_offset(tau_s: np.ndarray, event: SpeedChange, delta_v: float) -> np.ndarray:
    """Trapezoidal speed offset: ramp to ``delta_v`` at the event rate, hold, ramp back."""
    ramp = abs(delta_v) / event.rate_mps2
    if ramp == 0.0:
        return np.zeros_like(tau_s)
    up = np.clip(tau_s / ramp, 0.0, 1.0)
    if event.hold_s is None:
        return delta_v * up
    down = np.clip((tau_s - ramp - event.hold_s) / ramp, 0.0, 1.0)
    return delta_v * (up - down)


class VehicleMotion:
    """Stateful generator of speed and position for consecutive batches of a scenario."""

    def __init__(self, scenario: Scenario) -> None:
        self._fs = scenario.sample_rate_hz
        self._profile = scenario.speed
        self._pending = [_Pending(e) for e in (*scenario.speed_changes, *scenario.lane_changes)]
        self._active: list[_Active] = []
        self._last_position = 0.0
        self._last_speed: float | None = None

    def _event_duration_samples(self, event: LaneChange | SpeedChange, delta_v: float) -> int:
        if isinstance(event, LaneChange):
            seconds = event.duration_s
        elif event.hold_s is None:
            return -1
        else:
            seconds = 2.0 * abs(delta_v) / event.rate_mps2 + event.hold_s
        return int(np.ceil(seconds * self._fs)) + 1

    def _speed(self, index: np.ndarray) -> np.ndarray:
        t = index / self._fs
        v = np.interp(t, self._profile.times_s, self._profile.speeds_mps)
        for act in self._active:
            if isinstance(act.event, SpeedChange):
                v = v + speed_change_offset((index - act.start_index) / self._fs, act.event,
                                            act.delta_v)
        return np.maximum(v, 0.0)

    def _position(self, v: np.ndarray) -> np.ndarray:
        """Trapezoidal integral of speed; the first sample of the run is at 0 m."""
        first = v[0] if self._last_speed is None else self._last_speed
        step = 0.5 * (np.concatenate(([first], v[:-1])) + v) / self._fs
        if self._last_speed is None:
            step[0] = 0.0
        return np.cumsum(np.concatenate(([self._last_position], step)))[1:]

    def _next_start(self, index: np.ndarray, x: np.ndarray) -> tuple[int, _Pending] | None:
        """Earliest pending trigger inside this batch (ties: scenario order)."""
        best: tuple[int, _Pending] | None = None
        for pending in self._pending:
            value = pending.trigger.occurrence(pending.occurrence)
            if value is None:
                continue
            if pending.trigger.at_time_s is not None:
                start = max(int(np.ceil(value * self._fs - 1e-9)), int(index[0]))
                if start > index[-1]:
                    continue
            else:
                j = int(np.searchsorted(x, value, side="left"))
                if j >= len(x):
                    continue
                start = int(index[j])
            if best is None or start < best[0]:
                best = (start, pending)
        return best

    def step(self, first_index: int, n: int) -> MotionBatch:
        """Kinematics of samples ``first_index .. first_index + n - 1`` (call in order)."""
        index = np.arange(first_index, first_index + n)
        while True:
            v = self._speed(index)
            x = self._position(v)
            found = self._next_start(index, x)
            if found is None:
                break
            start, pending = found
            event = pending.event
            delta_v = 0.0
            if isinstance(event, SpeedChange):
                delta_v = event.to_speed_mps - float(v[start - first_index])
            length = self._event_duration_samples(event, delta_v)
            end = None if length < 0 else start + length
            self._active.append(_Active(event, start, end, delta_v))
            pending.occurrence += 1
        lateral = np.zeros(n)
        for act in self._active:
            if isinstance(act.event, LaneChange):
                lateral += lane_change_accel((index - act.start_index) / self._fs, act.event)
        last = first_index + n
        self._active = [a for a in self._active if a.end_index is None or a.end_index > last]
        self._last_position = float(x[-1])
        self._last_speed = float(v[-1])
        return MotionBatch(v, x, lateral)

"""What the in-cab display shows, without ROS: the newest values, how old they are, the
friction trend over the last stretch of road and the faults in plain words.

Times are seconds of one monotonic clock (when each value arrived); distances are
integrated from the speed of the friction estimates. SI and °C inside, °F and mph in the
snapshot only (the edge of the graph, REP-103).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Any

from snowplow_runtime.units import METRES_PER_MILE, SECONDS_PER_HOUR, celsius_to_fahrenheit

DIAGNOSTIC_LEVELS = {0: 'ok', 1: 'warning', 2: 'error', 3: 'stale'}
DECISIONS = {0: 'unknown', 1: 'friction OK', 2: 'LOW FRICTION'}


@dataclass(frozen=True)
class DisplayConfig:
    """Bands, staleness limits and the trend's length."""

    mu_red_below: float = 0.3
    mu_yellow_below: float = 0.6  # report §3.2: low friction below 0.6
    stale_s: float = 1.0
    """s; a friction, decision, applicator or controller value older than this is stale."""
    temperature_stale_s: float = 5.0
    diagnostics_stale_s: float = 5.0
    """s; a /diagnostics status not renewed for this long is itself reported."""
    trend_m: float = 500.0
    trend_step_m: float = 5.0


@dataclass(frozen=True)
class FleetHintView:
    """Another truck's low-friction report near this one, as the controller sees it."""

    truck: str
    age_s: float
    distance_m: float
    active: bool
    """The controller's spreading is driven by it."""


@dataclass
class _Value:
    t: float
    data: dict[str, Any]


class CabViewModel:
    """The latest of every input; `snapshot(now)` is what the page draws."""

    def __init__(self, config: DisplayConfig | None = None) -> None:
        self.config = config or DisplayConfig()
        self._values: dict[str, _Value] = {}
        self._diagnostics: dict[str, tuple[float, int, str]] = {}
        self._trend: deque[tuple[float, float]] = deque()  # (distance m, mu)
        self._distance_m = 0.0
        self._last_speed: tuple[float, float] | None = None  # (t, m/s)
        self._spot_start_m: float | None = None

    # --- inputs ----------------------------------------------------------------------
    def on_estimate(self, t: float, mu: float, valid: bool, speed_mps: float,
                    stamp: float) -> None:
        """The newest estimate of a batch; `stamp` is its acquisition time (s, epoch)."""
        self._advance(t, speed_mps)
        self._values['friction'] = _Value(t, {'mu': mu, 'valid': valid, 'stamp': stamp})
        if valid and math.isfinite(mu):
            step = self.config.trend_step_m
            if not self._trend or self._distance_m - self._trend[-1][0] >= step:
                self._trend.append((self._distance_m, mu))
            while self._trend and self._distance_m - self._trend[0][0] > self.config.trend_m:
                self._trend.popleft()

    def on_decision(self, t: float, decision: int, reason: str) -> None:
        self._values['decision'] = _Value(t, {
            'text': DECISIONS.get(decision, f'not known ({decision})'),
            'low': decision == 2, 'reason': reason})

    def on_temperature(self, which: str, t: float, celsius: float) -> None:
        """`which`: 'pavement' or 'air'."""
        self._values[which] = _Value(t, {'f': celsius_to_fahrenheit(celsius)})

    def on_applicator(self, t: float, on: bool, fault: str, output: int) -> None:
        if on and self._spot_start_m is None:
            self._spot_start_m = self._distance_m
        elif not on:
            self._spot_start_m = None
        self._values['applicator'] = _Value(t, {'on': on, 'fault': fault,
                                                'unknown': output == 2})

    def on_controller(self, t: float, mode: str, would_apply: bool, command_on: bool,
                      reason: str, blast_remaining_s: float,
                      hint: FleetHintView | None = None) -> None:
        """The controller's status; `hint`, the fleet hint it sees near the truck."""
        self._values['controller'] = _Value(t, {
            'mode': mode, 'would_apply': would_apply, 'command_on': command_on,
            'reason': reason, 'blast_remaining_s': blast_remaining_s,
            'hint': None if hint is None else {
                'truck': hint.truck, 'age_s': round(hint.age_s, 1),
                'distance_m': round(hint.distance_m, 1), 'active': hint.active}})

    def on_diagnostic(self, t: float, name: str, level: int, message: str) -> None:
        self._diagnostics[name] = (t, level, message)

    def on_material(self, t: float, totals: dict[str, float]) -> None:
        """Material used this shift: {material: amount (lb)}."""
        self._values['material'] = _Value(t, {'totals': dict(totals)})

    def _advance(self, t: float, speed_mps: float) -> None:
        if not math.isfinite(speed_mps) or speed_mps < 0.0:
            return
        if self._last_speed is not None and t > self._last_speed[0]:
            self._distance_m += self._last_speed[1] * (t - self._last_speed[0])
        self._last_speed = (t, speed_mps)

    # --- output ----------------------------------------------------------------------
    def band(self, mu: float) -> str:
        if mu < self.config.mu_red_below:
            return 'red'
        return 'yellow' if mu < self.config.mu_yellow_below else 'green'

    def faults(self, now: float) -> list[dict[str, str]]:
        """Every /diagnostics status above OK, and every one that stopped coming."""
        found = []
        for name, (t, level, message) in sorted(self._diagnostics.items()):
            age = now - t
            if age > self.config.diagnostics_stale_s:
                found.append({'level': 'stale',
                              'text': f'{name}: not reported for {age:.0f} s'})
            elif level != 0:
                found.append({'level': DIAGNOSTIC_LEVELS.get(level, 'error'),
                              'text': f'{name}: {message}'})
        return found

    def snapshot(self, now: float) -> dict[str, Any]:
        """Everything the page shows, JSON-ready; each value carries `age_s` and `stale`."""
        out: dict[str, Any] = {}
        for key, value in self._values.items():
            limit = self.config.temperature_stale_s if key in ('pavement', 'air') \
                else self.config.stale_s
            age = now - value.t
            entry = dict(value.data, age_s=round(age, 3), stale=age > limit)
            if key == 'friction':
                entry['band'] = self.band(entry['mu']) if entry['valid'] else 'none'
            out[key] = entry
        if self._last_speed is not None and 'friction' in out:
            out['speed_mph'] = self._last_speed[1] * SECONDS_PER_HOUR / METRES_PER_MILE
        here = self._distance_m
        out['trend'] = [[round(d - here, 1), round(mu, 3)] for d, mu in self._trend]
        out['spot_m'] = None if self._spot_start_m is None else here - self._spot_start_m
        out['faults'] = self.faults(now)
        return out

"""Another truck's low-friction report as a bounded hint for the controller, without ROS.

`fleet_link_node` publishes the fleet's low-friction segments near the truck; the
controller keeps them in a `HintBook` and asks it, every control step, for the nearest
report that is still usable: reported within `max_age_s` (0 turns hints off, the default),
with the truck's own GNSS fix at most `fix_timeout_s` old and within `distance_m` of the
report's path. Times are the controller's clock in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise
import math

from applicator_control.errors import ConfigurationError, InvalidInputError
from applicator_control.treatment_record.fix_track import EARTH_RADIUS_M, LatLon


@dataclass(frozen=True)
class HintConfig:
    """Which reports of other trucks may drive spreading; `max_age_s` 0: none."""

    max_age_s: float = 0.0
    distance_m: float = 15.0
    fix_timeout_s: float = 2.0
    max_hints: int = 1000

    def __post_init__(self) -> None:
        if not self.max_age_s >= 0.0:
            raise ConfigurationError('fleet hint max_age_s must be >= 0 (0: hints off)')
        for name in ('distance_m', 'fix_timeout_s'):
            if not getattr(self, name) > 0.0:
                raise ConfigurationError(f'fleet hint {name} must be > 0')
        if self.max_hints < 1:
            raise ConfigurationError('fleet hint max_hints must be >= 1')

    @property
    def enabled(self) -> bool:
        return self.max_age_s > 0.0


@dataclass(frozen=True)
class FleetHint:
    """A low-friction segment another truck measured, ended at `reported_at`."""

    truck: str
    reported_at: float
    path: tuple[LatLon, ...]
    mu: float


@dataclass(frozen=True)
class HintMatch:
    """A usable hint at a control step, and when it stops being usable."""

    hint: FleetHint
    age_s: float
    distance_m: float
    fix_stamp: float

    def describe(self, now: float) -> str:
        return (f'fleet hint from truck {self.hint.truck}, age {now - self.hint.reported_at:.0f}'
                f' s, {self.distance_m:.0f} m')


def distance_to_path_m(point: LatLon, path: tuple[LatLon, ...]) -> float:
    """Distance from `point` to the polyline `path` (m), on a local equirectangular
    projection (exact enough over the tens of metres a hint spans)."""
    lat0 = math.radians(point[0])

    def xy(p: LatLon) -> tuple[float, float]:
        return (math.radians(p[1] - point[1]) * EARTH_RADIUS_M * math.cos(lat0),
                math.radians(p[0] - point[0]) * EARTH_RADIUS_M)
    xys = [xy(p) for p in path]
    best = math.hypot(*xys[0])
    for (ax, ay), (bx, by) in pairwise(xys):
        dx, dy = bx - ax, by - ay
        span = dx * dx + dy * dy
        share = 0.0 if span == 0.0 else min(1.0, max(0.0, -(ax * dx + ay * dy) / span))
        best = min(best, math.hypot(ax + share * dx, ay + share * dy))
    return best


class HintBook:
    """The hints received and the truck's newest fix; `nearest` picks the usable one."""

    def __init__(self, config: HintConfig) -> None:
        self.config = config
        self._hints: list[FleetHint] = []
        self._fix: tuple[float, LatLon] | None = None

    def __len__(self) -> int:
        return len(self._hints)

    def add(self, hint: FleetHint) -> None:
        """Keep a hint (ignored while hints are off); InvalidInputError for a report
        without a finite path or time."""
        if not self.config.enabled:
            return
        if not hint.path or not math.isfinite(hint.reported_at) or not all(
                math.isfinite(c) for p in hint.path for c in p):
            raise InvalidInputError(f'fleet hint from {hint.truck!r} has no usable path/time')
        self._hints.append(hint)
        if len(self._hints) > self.config.max_hints:  # the oldest reports go first
            self._hints.sort(key=lambda h: h.reported_at)
            del self._hints[:len(self._hints) - self.config.max_hints]

    def on_fix(self, stamp: float, lat: float, lon: float) -> None:
        if math.isfinite(lat) and math.isfinite(lon) and math.isfinite(stamp):
            self._fix = (stamp, (lat, lon))

    def clear(self) -> None:
        """Forget hints and fix (a new time line)."""
        self._hints.clear()
        self._fix = None

    def fix_expiry(self) -> float:
        """When the newest fix stops counting; -inf without one."""
        return -math.inf if self._fix is None else self._fix[0] + self.config.fix_timeout_s

    def end_of(self, hint: FleetHint) -> float:
        """When `hint` stops being usable: its age limit or the fix's timeout."""
        return min(hint.reported_at + self.config.max_age_s, self.fix_expiry())

    def nearest(self, now: float) -> HintMatch | None:
        """The nearest hint (of equals, the newest) within `distance_m` of a fresh fix,
        not older than `max_age_s` (aged-out ones are dropped); None if there is none."""
        cfg = self.config
        if not cfg.enabled:
            return None
        self._hints = [h for h in self._hints if now - h.reported_at <= cfg.max_age_s]
        if self._fix is None or now > self.fix_expiry():
            return None
        stamp, here = self._fix
        best: HintMatch | None = None
        for hint in self._hints:
            distance = distance_to_path_m(here, hint.path)
            age = max(0.0, now - hint.reported_at)
            if distance <= cfg.distance_m and (
                    best is None or (distance, age) < (best.distance_m, best.age_s)):
                best = HintMatch(hint, age, distance, stamp)
        return best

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
    """The hints received and the truck's newest fix; `nearest` picks the usable one.

    The distances are worked out when a fix or a hint arrives (a few per second), not at
    every control step, and only for the hints whose bounding box is near the fix.
    """

    def __init__(self, config: HintConfig) -> None:
        self.config = config
        self._hints: list[tuple[FleetHint, tuple[float, float, float, float]]] = []
        """Each hint with its bounding box (lat min, lat max, lon min, lon max)."""
        self._fix: tuple[float, LatLon] | None = None
        self._near: list[tuple[float, FleetHint]] | None = []
        """(distance, hint) within `distance_m` of the fix, nearest then newest first;
        None: to be worked out again."""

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
        lats, lons = [p[0] for p in hint.path], [p[1] for p in hint.path]
        self._hints.append((hint, (min(lats), max(lats), min(lons), max(lons))))
        if len(self._hints) > self.config.max_hints:  # the oldest reports go first
            self._hints.sort(key=lambda entry: entry[0].reported_at)
            del self._hints[:len(self._hints) - self.config.max_hints]
        self._near = None

    def on_fix(self, stamp: float, lat: float, lon: float) -> None:
        """The truck's newest fix; hints too old by its stamp are dropped."""
        if math.isfinite(lat) and math.isfinite(lon) and math.isfinite(stamp):
            self._fix = (stamp, (lat, lon))
            self._hints = [entry for entry in self._hints
                           if stamp - entry[0].reported_at <= self.config.max_age_s]
            self._near = None

    def clear(self) -> None:
        """Forget hints and fix (a new time line)."""
        self._hints.clear()
        self._fix = None
        self._near = []

    def fix_expiry(self) -> float:
        """When the newest fix stops counting; -inf without one."""
        return -math.inf if self._fix is None else self._fix[0] + self.config.fix_timeout_s

    def end_of(self, hint: FleetHint) -> float:
        """When `hint` stops being usable: its age limit or the fix's timeout."""
        return min(hint.reported_at + self.config.max_age_s, self.fix_expiry())

    def nearest(self, now: float) -> HintMatch | None:
        """The nearest hint (of equals, the newest) within `distance_m` of a fresh fix,
        not older than `max_age_s`; None if there is none (or hints are off)."""
        cfg = self.config
        if not cfg.enabled or self._fix is None or now > self.fix_expiry():
            return None
        for distance, hint in self._near_fix():
            if now - hint.reported_at <= cfg.max_age_s:
                return HintMatch(hint, max(0.0, now - hint.reported_at), distance,
                                 self._fix[0])
        return None

    def _near_fix(self) -> list[tuple[float, FleetHint]]:
        if self._near is None:
            _, (lat, lon) = self._fix
            reach = self.config.distance_m
            dlat = 1.01 * math.degrees(reach / EARTH_RADIUS_M)  # the box, with a margin
            dlon = dlat / max(math.cos(math.radians(lat)), 1e-6)
            near = []
            for hint, (lat0, lat1, lon0, lon1) in self._hints:
                if lat0 - dlat <= lat <= lat1 + dlat and lon0 - dlon <= lon <= lon1 + dlon:
                    distance = distance_to_path_m((lat, lon), hint.path)
                    if distance <= reach:
                        near.append((distance, -hint.reported_at, hint))
            near.sort(key=lambda entry: entry[:2])
            self._near = [(distance, hint) for distance, _, hint in near]
        return self._near

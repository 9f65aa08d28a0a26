"""Where the truck was at a time, from stamped GNSS fixes (interpolated, briefly
extrapolated, never guessed across a gap)."""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from itertools import pairwise
import math

LatLon = tuple[float, float]
"""Degrees, WGS 84 (EPSG:4326)."""


class FixTrack:
    """Stamped fixes; `position(t)` interpolates between fixes at most `timeout_s` apart and
    extrapolates from the last two for up to `timeout_s` past the newest one."""

    def __init__(self, timeout_s: float) -> None:
        self.timeout_s = timeout_s
        self._times: list[float] = []
        self._points: list[LatLon] = []

    def add(self, t: float, lat: float, lon: float) -> None:
        """Add a fix; a non-finite one, or one older than the newest, is ignored."""
        if not (math.isfinite(lat) and math.isfinite(lon)) or \
                (self._times and t <= self._times[-1]):
            return
        self._times.append(t)
        self._points.append((lat, lon))

    def position(self, t: float) -> LatLon | None:
        """Position at t, or None without a fix close enough in time."""
        times, points, timeout = self._times, self._points, self.timeout_s
        i = bisect_right(times, t)  # times[i - 1] <= t < times[i]
        if 0 < i < len(times) and times[i] - times[i - 1] <= timeout:
            return _between(times[i - 1], points[i - 1], times[i], points[i], t)
        if i == len(times) and i and t - times[-1] <= timeout:
            if i >= 2 and times[-1] - times[-2] <= timeout:
                return _between(times[-2], points[-2], times[-1], points[-1], t)
            return points[-1]
        if i < len(times) and times[i] - t <= timeout:
            return points[i]
        if i and t - times[i - 1] <= timeout:
            return points[i - 1]
        return None

    def fixes_between(self, start: float, end: float) -> list[LatLon]:
        """The fixes stamped strictly between start and end."""
        return self._points[bisect_right(self._times, start):bisect_left(self._times, end)]

    def prune(self, before: float) -> None:
        """Forget fixes no later lookup needs (two are kept before `before`)."""
        i = bisect_right(self._times, before) - 2
        if i > 0:
            del self._times[:i]
            del self._points[:i]


def _between(t0: float, p0: LatLon, t1: float, p1: LatLon, t: float) -> LatLon:
    share = (t - t0) / (t1 - t0)
    return (p0[0] + share * (p1[0] - p0[0]), p0[1] + share * (p1[1] - p0[1]))


EARTH_RADIUS_M = 6371008.8
"""Mean radius of the WGS 84 ellipsoid (IUGG)."""


def haversine_m(a: LatLon, b: LatLon) -> float:
    """Great-circle distance between two points, m."""
    lat0, lat1 = math.radians(a[0]), math.radians(b[0])
    h = math.sin((lat1 - lat0) / 2) ** 2 + \
        math.cos(lat0) * math.cos(lat1) * math.sin(math.radians(b[1] - a[1]) / 2) ** 2
    return 2 * EARTH_RADIUS_M * math.asin(math.sqrt(h))


def path_length_m(path: list[LatLon] | tuple[LatLon, ...]) -> float:
    """Length of a polyline, m."""
    return sum(haversine_m(a, b) for a, b in pairwise(path))

"""The district's current friction map: segments merged by road position (a grid of
cells on the segments' midpoints) and time (the newest reports of each cell), with ages."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
import math

from applicator_control.fleet.segment_codec import FleetSegment
from applicator_control.treatment_record.fix_track import EARTH_RADIUS_M


@dataclass(frozen=True)
class MapCell:
    """The friction of one cell of road now: the mean of the reports close to the newest."""

    lat: float              # deg, mean midpoint of the merged reports
    lon: float
    mu: float               # mean of the merged reports' mu_mean
    mu_min: float           # lowest mu_min among them
    age_s: float            # s since the newest report ended
    reports: int            # segments merged
    trucks: tuple[str, ...]


def cell_index(lat: float, lon: float, cell_m: float) -> tuple[int, int]:
    """Grid cell of a point: `cell_m` squares on an equirectangular projection."""
    y = math.radians(lat) * EARTH_RADIUS_M
    x = math.radians(lon) * EARTH_RADIUS_M * math.cos(math.radians(lat))
    return math.floor(y / cell_m), math.floor(x / cell_m)


def current_map(segments: Iterable[FleetSegment], now: float, *, cell_m: float = 25.0,
                max_age_s: float = 6 * 3600.0, window_s: float = 900.0) -> list[MapCell]:
    """Cells of the segments ended within `max_age_s` before `now`, each the mean of its
    reports ended within `window_s` of its newest one (older ones are superseded).
    Segments without a fix or a valid friction are left out."""
    cells: dict[tuple[int, int], list[FleetSegment]] = defaultdict(list)
    for s in segments:
        mid = s.midpoint
        if mid is None or math.isnan(s.mu_mean) or now - s.end_time > max_age_s:
            continue
        cells[cell_index(*mid, cell_m)].append(s)
    merged = []
    for reports in cells.values():
        newest = max(r.end_time for r in reports)
        recent = [r for r in reports if newest - r.end_time <= window_s]
        mids = [r.midpoint for r in recent]
        merged.append(MapCell(
            lat=sum(m[0] for m in mids) / len(mids), lon=sum(m[1] for m in mids) / len(mids),
            mu=sum(r.mu_mean for r in recent) / len(recent),
            mu_min=min(r.mu_min for r in recent if not math.isnan(r.mu_min)) if any(
                not math.isnan(r.mu_min) for r in recent) else math.nan,
            age_s=now - newest, reports=len(recent),
            trucks=tuple(sorted({r.truck for r in recent}))))
    return sorted(merged, key=lambda c: (c.lat, c.lon))

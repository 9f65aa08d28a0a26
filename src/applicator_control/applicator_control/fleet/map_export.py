"""The district map out of the store: GeoJSON (segments and current cells) and a PNG."""

from __future__ import annotations

from collections.abc import Sequence
import json
import math
from pathlib import Path

from applicator_control.fleet.friction_map import MapCell
from applicator_control.fleet.segment_codec import FleetSegment


def _num(x: float) -> float | None:
    return None if math.isnan(x) else x


def geojson(segments: Sequence[FleetSegment], cells: Sequence[MapCell], now: float) -> dict:
    """A FeatureCollection: a LineString per segment with a fix, a Point per map cell."""
    features = []
    for s in segments:
        if len(s.latitude) < 2:
            continue
        features.append({
            'type': 'Feature',
            'geometry': {'type': 'LineString',
                         'coordinates': [[lon, lat] for lat, lon in
                                         zip(s.latitude, s.longitude, strict=True)]},
            'properties': {'kind': 'segment', 'agency': s.agency, 'truck': s.truck,
                           'shift': s.shift, 'seq': s.seq, 'end_time': s.end_time,
                           'age_s': now - s.end_time, 'mu_mean': _num(s.mu_mean),
                           'mu_min': _num(s.mu_min), 'decision': s.decision,
                           'pavement_temperature': _num(s.pavement_temperature),
                           'applicator_on': s.applicator_on,
                           'material_placed': s.material_placed, 'flags': s.flags}})
    for c in cells:
        features.append({
            'type': 'Feature', 'geometry': {'type': 'Point', 'coordinates': [c.lon, c.lat]},
            'properties': {'kind': 'cell', 'mu': c.mu, 'mu_min': _num(c.mu_min),
                           'age_s': c.age_s, 'reports': c.reports, 'trucks': list(c.trucks)}})
    return {'type': 'FeatureCollection', 'features': features}


def write_geojson(path: Path, segments: Sequence[FleetSegment], cells: Sequence[MapCell],
                  now: float) -> None:
    path.write_text(json.dumps(geojson(segments, cells, now), allow_nan=False))


def write_png(path: Path, cells: Sequence[MapCell], title: str) -> None:
    """The current map's cells coloured by friction (red low, green high)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 7), dpi=100)
    if cells:
        points = ax.scatter([c.lon for c in cells], [c.lat for c in cells],
                            c=[c.mu for c in cells], cmap='RdYlGn', vmin=0.0, vmax=1.0, s=12)
        fig.colorbar(points, ax=ax, label='friction μ (mean of the newest reports)')
        ax.set_aspect(1.0 / math.cos(math.radians(sum(c.lat for c in cells) / len(cells))))
    else:
        ax.text(0.5, 0.5, 'no segments', ha='center', transform=ax.transAxes)
    ax.ticklabel_format(useOffset=False)
    ax.set_xlabel('longitude (deg)')
    ax.set_ylabel('latitude (deg)')
    ax.set_title(title)
    fig.savefig(path)
    plt.close(fig)

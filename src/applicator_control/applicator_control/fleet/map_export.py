"""The district map out of the store: GeoJSON or GeoPackage (segments and current cells)
and a PNG."""

from __future__ import annotations

from collections.abc import Sequence
import json
import math
from pathlib import Path
import sqlite3

from applicator_control.fleet.friction_map import MapCell
from applicator_control.fleet.segment_codec import FleetSegment
from applicator_control.treatment_record.geopackage import (
    APPLICATION_ID,
    GPKG_SCHEMA,
    USER_VERSION,
    WGS84,
    encode_linestring,
    encode_point,
    iso_time,
)

SEGMENT_LAYER = 'fleet_segments'
CELL_LAYER = 'friction_cells'
_LAYERS = f"""
CREATE TABLE {SEGMENT_LAYER} (
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, geom LINESTRING, agency TEXT, truck TEXT,
  shift TEXT, seq INTEGER, end_time DATETIME, age_s REAL, mu_mean REAL, mu_min REAL,
  decision INTEGER, pavement_temp_c REAL, applicator_on BOOLEAN, material_lb REAL,
  flags INTEGER);
CREATE TABLE {CELL_LAYER} (
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, geom POINT, mu REAL, mu_min REAL,
  age_s REAL, reports INTEGER, trucks TEXT);
INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('{SEGMENT_LAYER}', 'features', '{SEGMENT_LAYER}', 'the segments of every truck', {WGS84}),
  ('{CELL_LAYER}', 'features', '{CELL_LAYER}', 'the current friction map', {WGS84});
INSERT INTO gpkg_geometry_columns VALUES
  ('{SEGMENT_LAYER}', 'geom', 'LINESTRING', {WGS84}, 0, 0),
  ('{CELL_LAYER}', 'geom', 'POINT', {WGS84}, 0, 0);
"""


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


def write_geopackage(path: Path, segments: Sequence[FleetSegment], cells: Sequence[MapCell],
                     now: float) -> None:
    """An OGC GeoPackage with the layers `fleet_segments` (LineStrings, as in the GeoJSON)
    and `friction_cells` (Points); an existing file is replaced whole."""
    part = path.with_name(path.name + '.part')
    part.unlink(missing_ok=True)
    db = sqlite3.connect(part)
    try:
        db.execute(f'PRAGMA application_id = {APPLICATION_ID}')
        db.execute(f'PRAGMA user_version = {USER_VERSION}')
        db.executescript(f'BEGIN;{GPKG_SCHEMA}{_LAYERS}COMMIT;')
        with db:
            db.executemany(
                f'INSERT INTO {SEGMENT_LAYER} (geom, agency, truck, shift, seq, end_time, '
                'age_s, mu_mean, mu_min, decision, pavement_temp_c, applicator_on, '
                'material_lb, flags) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)',
                [(encode_linestring(list(zip(s.latitude, s.longitude, strict=True))),
                  s.agency, s.truck, s.shift, s.seq, iso_time(s.end_time), now - s.end_time,
                  _num(s.mu_mean), _num(s.mu_min), s.decision, _num(s.pavement_temperature),
                  s.applicator_on, s.material_placed, s.flags)
                 for s in segments if len(s.latitude) >= 2])
            db.executemany(
                f'INSERT INTO {CELL_LAYER} (geom, mu, mu_min, age_s, reports, trucks) '
                'VALUES (?,?,?,?,?,?)',
                [(encode_point((c.lat, c.lon)), c.mu, _num(c.mu_min), c.age_s, c.reports,
                  ','.join(c.trucks)) for c in cells])
    finally:
        db.close()
    part.replace(path)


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

"""The treatment record as an OGC GeoPackage (1.3), written with the standard library.

One LINESTRING feature per road segment in `treatment_segments` (EPSG:4326, x = longitude,
y = latitude; NULL geometry without a fix) and one row per logger start in
`treatment_runs`. Each segment is one committed transaction with a full sync, so a power
cut loses at most the segment being written; a file opened again is appended to. A file
that is not such a GeoPackage, or is damaged, raises RecordError with one line saying so.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
from dataclasses import dataclass
from datetime import UTC, datetime
import json
import math
from pathlib import Path
import sqlite3
import struct

from applicator_control.errors import RecordError
from applicator_control.treatment_record.fix_track import LatLon
from applicator_control.treatment_record.segmenter import Decision, Flag, SegmentRecord

APPLICATION_ID = 0x47504B47  # 'GPKG'
USER_VERSION = 10300         # GeoPackage 1.3
SEGMENTS = 'treatment_segments'
RUNS = 'treatment_runs'
WGS84 = 4326

FLAG_COLUMNS = {flag: flag.name.lower() for flag in Flag}
COLUMNS = {
    # name: (SQL type, description)
    'run': ('INTEGER', 'logger start this segment was written by (treatment_runs)'),
    'start_time': ('DATETIME', 'UTC'),
    'end_time': ('DATETIME', 'UTC'),
    'duration_s': ('REAL', 's'),
    'start_distance_m': ('REAL', 'm, odometer of the shift at the start'),
    'length_m': ('REAL', 'm of road, integral of the speed'),
    'speed_mps': ('REAL', 'm/s, mean'),
    'start_lat': ('REAL', 'deg WGS 84'), 'start_lon': ('REAL', 'deg WGS 84'),
    'end_lat': ('REAL', 'deg WGS 84'), 'end_lon': ('REAL', 'deg WGS 84'),
    'mu_mean': ('REAL', 'friction coefficient, mean of the valid samples'),
    'mu_min': ('REAL', 'friction coefficient, minimum'),
    'mu_valid_share': ('REAL', 'share of samples with a valid estimate'),
    'decision': ('TEXT', 'low-friction decision: LOW, HIGH or UNKNOWN'),
    'pavement_temp_c': ('REAL', 'degC, mean'),
    'air_temp_c': ('REAL', 'degC, mean'),
    'applicator_on': ('BOOLEAN', 'the relay read back ON'),
    'time_on_s': ('REAL', 's the relay was ON'),
    'treated_m': ('REAL', 'm of road driven with the relay ON'),
    'material': ('TEXT', 'material set by the ON command; empty while off'),
    'rate_lb_per_lane_mile': ('REAL', 'lb per lane-mile'),
    'material_lb': ('REAL', 'lb placed = rate x treated lane-miles'),
    'flags': ('INTEGER', 'quality bits, 0 = every input good'),
    **{name: ('BOOLEAN', f'quality flag {name}') for name in FLAG_COLUMNS.values()},
}

GPKG_SCHEMA = f"""
CREATE TABLE gpkg_spatial_ref_sys (
  srs_name TEXT NOT NULL, srs_id INTEGER NOT NULL PRIMARY KEY, organization TEXT NOT NULL,
  organization_coordsys_id INTEGER NOT NULL, definition TEXT NOT NULL, description TEXT);
CREATE TABLE gpkg_contents (
  table_name TEXT NOT NULL PRIMARY KEY, data_type TEXT NOT NULL, identifier TEXT UNIQUE,
  description TEXT DEFAULT '',
  last_change DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  min_x DOUBLE, min_y DOUBLE, max_x DOUBLE, max_y DOUBLE, srs_id INTEGER,
  CONSTRAINT fk_gc_r_srs_id FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys(srs_id));
CREATE TABLE gpkg_geometry_columns (
  table_name TEXT NOT NULL, column_name TEXT NOT NULL, geometry_type_name TEXT NOT NULL,
  srs_id INTEGER NOT NULL, z TINYINT NOT NULL, m TINYINT NOT NULL,
  CONSTRAINT pk_geom_cols PRIMARY KEY (table_name, column_name),
  CONSTRAINT fk_gc_tn FOREIGN KEY (table_name) REFERENCES gpkg_contents(table_name),
  CONSTRAINT fk_gc_srs FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys (srs_id));
INSERT INTO gpkg_spatial_ref_sys VALUES
  ('Undefined cartesian SRS', -1, 'NONE', -1, 'undefined', 'undefined cartesian coordinate reference system'),
  ('Undefined geographic SRS', 0, 'NONE', 0, 'undefined', 'undefined geographic coordinate reference system'),
  ('WGS 84 geodetic', {WGS84}, 'EPSG', {WGS84}, 'GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],AXIS["Latitude",NORTH],AXIS["Longitude",EAST],AUTHORITY["EPSG","4326"]]', 'longitude/latitude coordinates in decimal degrees on the WGS 84 spheroid');
"""  # noqa: E501 - the WKT of EPSG:4326 as GDAL writes it
"""The tables every GeoPackage holds, with EPSG:4326."""

_SCHEMA = GPKG_SCHEMA + f"""
CREATE TABLE {SEGMENTS} (
  fid INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, geom LINESTRING,
  {', '.join(f'{name} {sql_type}' for name, (sql_type, _) in COLUMNS.items())});
CREATE TABLE {RUNS} (
  id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, started DATETIME NOT NULL,
  settings TEXT NOT NULL);
INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('{SEGMENTS}', 'features', '{SEGMENTS}',
   'de-icing treatment record: one row per road segment', {WGS84}),
  ('{RUNS}', 'attributes', '{RUNS}', 'logger starts appending to this shift', NULL);
INSERT INTO gpkg_geometry_columns VALUES ('{SEGMENTS}', 'geom', 'LINESTRING', {WGS84}, 0, 0);
"""


def iso_time(epoch_s: float) -> str:
    """GeoPackage DATETIME: ISO 8601 UTC with milliseconds."""
    return datetime.fromtimestamp(epoch_s, UTC).strftime('%Y-%m-%dT%H:%M:%S.%f')[:-3] + 'Z'


def epoch_seconds(iso: str) -> float:
    return datetime.strptime(iso, '%Y-%m-%dT%H:%M:%S.%fZ').replace(tzinfo=UTC).timestamp()


def _blob_header(xs: list[float], ys: list[float], srs_id: int) -> bytes:
    """Little-endian GeoPackage blob header with an xy envelope."""
    return b'GP' + bytes([0, 0b0000_0011]) + struct.pack(
        '<i4d', srs_id, min(xs), max(xs), min(ys), max(ys))


def encode_linestring(path: tuple[LatLon, ...] | list[LatLon], srs_id: int = WGS84) -> bytes:
    """GeoPackage geometry blob (little-endian, xy envelope) of a WKB LineString."""
    xs, ys = [lon for _, lon in path], [lat for lat, _ in path]
    points = b''.join(struct.pack('<2d', x, y) for x, y in zip(xs, ys, strict=True))
    return _blob_header(xs, ys, srs_id) + struct.pack('<BII', 1, 2, len(path)) + points


def encode_point(point: LatLon, srs_id: int = WGS84) -> bytes:
    """GeoPackage geometry blob of a WKB Point."""
    lat, lon = point
    return _blob_header([lon], [lat], srs_id) + struct.pack('<BI2d', 1, 1, lon, lat)


_ENVELOPE_BYTES = {0: 0, 1: 32, 2: 48, 3: 48, 4: 64}


def decode_linestring(blob: bytes) -> tuple[LatLon, ...]:
    """(lat, lon) points of a GeoPackage LineString blob (() when empty)."""
    if blob[:2] != b'GP' or blob[2] != 0:
        raise RecordError('not a GeoPackage geometry blob')
    flags = blob[3]
    envelope = _ENVELOPE_BYTES.get((flags >> 1) & 0b111)
    if envelope is None:
        raise RecordError(f'bad geometry envelope indicator in flags {flags:#x}')
    wkb = blob[8 + envelope:]
    if flags & 0b1_0000 or not wkb:
        return ()
    order = '<' if wkb[0] == 1 else '>'
    kind, count = struct.unpack(f'{order}II', wkb[1:9])
    if kind != 2:
        raise RecordError(f'geometry type {kind} is not a LineString')
    values = struct.unpack(f'{order}{2 * count}d', wkb[9:9 + 16 * count])
    return tuple((values[i + 1], values[i]) for i in range(0, 2 * count, 2))


def segment_row(record: SegmentRecord, run: int) -> dict[str, object]:
    """The attribute columns of a segment (NULL for NaN)."""
    start = record.path[0] if record.path else (None, None)
    end = record.path[-1] if record.path else (None, None)
    row: dict[str, object] = {
        'run': run, 'start_time': iso_time(record.start_time),
        'end_time': iso_time(record.end_time), 'duration_s': record.duration_s,
        'start_distance_m': record.start_distance_m, 'length_m': record.length_m,
        'speed_mps': record.speed_mps, 'start_lat': start[0], 'start_lon': start[1],
        'end_lat': end[0], 'end_lon': end[1],
        'mu_mean': record.mu_mean, 'mu_min': record.mu_min,
        'mu_valid_share': record.mu_valid_share, 'decision': record.decision.name,
        'pavement_temp_c': record.pavement_temp_c, 'air_temp_c': record.air_temp_c,
        'applicator_on': record.applicator_on, 'time_on_s': record.time_on_s,
        'treated_m': record.treated_m, 'material': record.material,
        'rate_lb_per_lane_mile': record.rate_lb_per_lane_mile,
        'material_lb': record.material_lb, 'flags': int(record.flags),
    }
    for flag, name in FLAG_COLUMNS.items():
        row[name] = bool(record.flags & flag)
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in row.items()}


@dataclass(frozen=True)
class StoredSegment:
    """A segment read back from a record file."""

    fid: int
    run: int
    record: SegmentRecord


def _nan(value: float | None) -> float:
    return math.nan if value is None else float(value)


def _connect(path: Path, read_only: bool) -> sqlite3.Connection:
    uri = path.resolve().as_uri() + ('?mode=ro' if read_only else '')
    try:
        return sqlite3.connect(uri, uri=True, isolation_level=None)
    except sqlite3.Error as error:
        raise RecordError(f'{path}: cannot open: {error}') from None


class TreatmentRecord:
    """A shift's GeoPackage, created if absent (not when `read_only`), else validated."""

    def __init__(self, path: Path | str, read_only: bool = False) -> None:
        self.path = Path(path)
        if read_only and not self.path.is_file():
            raise RecordError(f'{self.path}: no such file')
        new = not self.path.exists() or self.path.stat().st_size == 0
        if new:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._db = _connect(self.path, read_only)
        try:
            if new:
                self._create()
            else:
                self._validate()
        except sqlite3.Error as error:
            self._db.close()
            raise RecordError(f'{self.path}: not a readable GeoPackage ({error})') from None
        except RecordError:
            self._db.close()
            raise
        if not read_only:
            self._db.execute('PRAGMA synchronous = FULL')

    def _create(self) -> None:
        db = self._db
        db.execute(f'PRAGMA application_id = {APPLICATION_ID}')
        db.execute(f'PRAGMA user_version = {USER_VERSION}')
        db.executescript(f'BEGIN;{_SCHEMA}COMMIT;')

    def _validate(self) -> None:
        db = self._db
        application_id = db.execute('PRAGMA application_id').fetchone()[0]
        if application_id != APPLICATION_ID:
            raise RecordError(f'{self.path}: not a GeoPackage (SQLite application_id '
                              f'{application_id:#x}, not GPKG)')
        check = db.execute('PRAGMA quick_check').fetchone()[0]
        if check != 'ok':
            raise RecordError(f'{self.path}: damaged GeoPackage: {check}')
        columns = {row[1] for row in db.execute(f'PRAGMA table_info({SEGMENTS})')}
        if not columns:
            raise RecordError(f'{self.path}: a GeoPackage without a treatment record '
                              f'(no table {SEGMENTS})')
        missing = {'fid', 'geom', *COLUMNS} - columns
        if missing:
            raise RecordError(f'{self.path}: {SEGMENTS} lacks the columns '
                              f'{", ".join(sorted(missing))}')

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> TreatmentRecord:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start_run(self, started: float, settings: dict[str, object]) -> int:
        """Register a logger start; returns its run number."""
        with self._transaction():
            cursor = self._db.execute(f'INSERT INTO {RUNS} (started, settings) VALUES (?, ?)',
                                      (iso_time(started), json.dumps(settings, sort_keys=True)))
        return int(cursor.lastrowid)

    def append(self, record: SegmentRecord, run: int) -> int:
        """Write one segment in its own durable transaction; returns its fid."""
        row = segment_row(record, run)
        geom = encode_linestring(record.path) if record.path else None
        names = ', '.join(['geom', *row])
        marks = ', '.join('?' * (len(row) + 1))
        with self._transaction():
            cursor = self._db.execute(f'INSERT INTO {SEGMENTS} ({names}) VALUES ({marks})',
                                      (geom, *row.values()))
            if record.path:
                lats, lons = [p[0] for p in record.path], [p[1] for p in record.path]
                self._db.execute(
                    'UPDATE gpkg_contents SET min_x = min(coalesce(min_x, ?), ?), '
                    'min_y = min(coalesce(min_y, ?), ?), max_x = max(coalesce(max_x, ?), ?), '
                    'max_y = max(coalesce(max_y, ?), ?) WHERE table_name = ?',
                    (min(lons), min(lons), min(lats), min(lats), max(lons), max(lons),
                     max(lats), max(lats), SEGMENTS))
            self._db.execute(
                "UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now') "
                'WHERE table_name = ?', (SEGMENTS,))
        return int(cursor.lastrowid)

    def _transaction(self) -> _Transaction:
        return _Transaction(self._db)

    def segments(self) -> Iterator[StoredSegment]:
        """Every segment in the order written."""
        names = ['fid', 'geom', *COLUMNS]
        try:
            rows = self._db.execute(f'SELECT {", ".join(names)} FROM {SEGMENTS} ORDER BY fid')
            for values in rows:
                row = dict(zip(names, values, strict=True))
                yield StoredSegment(row['fid'], row['run'], _record(row))
        except sqlite3.Error as error:
            raise RecordError(f'{self.path}: damaged GeoPackage ({error})') from None

    def runs(self) -> int:
        return self._db.execute(f'SELECT count(*) FROM {RUNS}').fetchone()[0]


class _Transaction:
    def __init__(self, db: sqlite3.Connection) -> None:
        self._db = db

    def __enter__(self) -> None:
        self._db.execute('BEGIN IMMEDIATE')

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is None:
            try:
                self._db.execute('COMMIT')
                return
            except sqlite3.Error:
                self._rollback()
                raise
        self._rollback()

    def _rollback(self) -> None:
        """Undo what is left of a failed transaction. SQLite may have rolled it back
        itself (a full disk, an I/O error); the error that failed it is the one raised."""
        if self._db.in_transaction:
            with contextlib.suppress(sqlite3.Error):
                self._db.execute('ROLLBACK')


def _record(row: dict[str, object]) -> SegmentRecord:
    try:
        return SegmentRecord(
            start_time=epoch_seconds(row['start_time']), end_time=epoch_seconds(row['end_time']),
            start_distance_m=float(row['start_distance_m']), length_m=float(row['length_m']),
            mu_mean=_nan(row['mu_mean']), mu_min=_nan(row['mu_min']),
            mu_valid_share=_nan(row['mu_valid_share']), decision=Decision[row['decision']],
            pavement_temp_c=_nan(row['pavement_temp_c']), air_temp_c=_nan(row['air_temp_c']),
            applicator_on=bool(row['applicator_on']), time_on_s=float(row['time_on_s']),
            treated_m=float(row['treated_m']), material=row['material'] or '',
            rate_lb_per_lane_mile=float(row['rate_lb_per_lane_mile']),
            material_lb=float(row['material_lb']), flags=Flag(row['flags']),
            path=decode_linestring(row['geom']) if row['geom'] else ())
    except (TypeError, ValueError, KeyError) as error:
        raise RecordError(f'segment {row.get("fid")}: bad value ({error})') from None

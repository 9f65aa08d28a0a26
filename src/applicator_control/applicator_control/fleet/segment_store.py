"""The district's store of every fleet segment, idempotent on (agency, truck, shift, seq):
SQLite by default (a laptop), PostgreSQL with PostGIS as an option."""

from __future__ import annotations

import math
from pathlib import Path
import sqlite3
import threading
import time
from typing import Protocol

from applicator_control.fleet.outbox import durable_sqlite
from applicator_control.fleet.segment_codec import FleetSegment, decode, encode
from applicator_control.treatment_record.fix_track import EARTH_RADIUS_M, haversine_m


class StoreError(RuntimeError):
    """The database refused or could not be reached: the segment is not stored."""


class SegmentStore(Protocol):
    def add(self, segment: FleetSegment) -> bool:
        """Store `segment`; False if it was already stored (nothing changes)."""

    def near(self, lat: float, lon: float, radius_m: float,
             newer_than: float) -> list[FleetSegment]:
        """Segments with a vertex within `radius_m` of the point, ending after `newer_than`."""

    def segments(self, newer_than: float = -math.inf) -> list[FleetSegment]:
        """Stored segments ending after `newer_than`, in the order they arrived."""

    def close(self) -> None: ...


def within(segment: FleetSegment, lat: float, lon: float, radius_m: float) -> bool:
    """A vertex of the segment's path lies within `radius_m` of the point."""
    return any(haversine_m((lat, lon), p) <= radius_m
               for p in zip(segment.latitude, segment.longitude, strict=True))


def bounding_box(lat: float, lon: float, radius_m: float) -> tuple[float, float, float, float]:
    """(lat_min, lat_max, lon_min, lon_max) holding the circle of `radius_m`."""
    dlat = math.degrees(radius_m / EARTH_RADIUS_M)
    dlon = dlat / max(math.cos(math.radians(lat)), 1e-6)
    return lat - dlat, lat + dlat, lon - dlon, lon + dlon


_SQLITE_SCHEMA = """
CREATE TABLE IF NOT EXISTS fleet_segment (
    arrival INTEGER PRIMARY KEY AUTOINCREMENT,
    agency TEXT NOT NULL, truck TEXT NOT NULL, shift TEXT NOT NULL, seq INTEGER NOT NULL,
    end_time REAL NOT NULL,
    lat_min REAL, lat_max REAL, lon_min REAL, lon_max REAL,
    mu_mean REAL,
    received REAL NOT NULL,
    record BLOB NOT NULL,
    UNIQUE (agency, truck, shift, seq)
);
CREATE INDEX IF NOT EXISTS fleet_segment_time ON fleet_segment (end_time);
CREATE INDEX IF NOT EXISTS fleet_segment_lat ON fleet_segment (lat_min, lat_max);
"""


class SqliteStore:
    """Segments in one SQLite file (WAL, one durable transaction per segment); `received`
    is the time each was stored."""

    def __init__(self, path: Path | str) -> None:
        self._lock = threading.Lock()
        self._db = durable_sqlite(path, _SQLITE_SCHEMA)

    def add(self, segment: FleetSegment) -> bool:
        box = _extent(segment)
        with self._lock:
            try:
                cur = self._db.execute(
                    'INSERT OR IGNORE INTO fleet_segment (agency, truck, shift, seq, end_time,'
                    ' lat_min, lat_max, lon_min, lon_max, mu_mean, received, record)'
                    ' VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)',
                    (segment.agency, segment.truck, segment.shift, segment.seq,
                     segment.end_time, *box, _sql_float(segment.mu_mean), time.time(),
                     encode(segment)))
            except sqlite3.Error as error:
                raise StoreError(f'SQLite: {error}') from None
        return cur.rowcount == 1

    def near(self, lat: float, lon: float, radius_m: float,
             newer_than: float) -> list[FleetSegment]:
        lat0, lat1, lon0, lon1 = bounding_box(lat, lon, radius_m)
        with self._lock:
            rows = self._db.execute(
                'SELECT record FROM fleet_segment WHERE end_time > ? AND lat_max >= ?'
                ' AND lat_min <= ? AND lon_max >= ? AND lon_min <= ? ORDER BY arrival',
                (newer_than, lat0, lat1, lon0, lon1)).fetchall()
        return [s for s in (decode(r[0]) for r in rows) if within(s, lat, lon, radius_m)]

    def segments(self, newer_than: float = -math.inf) -> list[FleetSegment]:
        with self._lock:
            rows = self._db.execute(
                'SELECT record FROM fleet_segment WHERE end_time > ? ORDER BY arrival',
                (_sql_float(newer_than, -1e300),)).fetchall()
        return [decode(r[0]) for r in rows]

    def close(self) -> None:
        with self._lock:
            self._db.close()


def _sql_float(x: float, nan: float | None = None) -> float | None:
    if math.isnan(x):
        return nan
    return max(min(x, 1e300), -1e300)


def _extent(segment: FleetSegment) -> tuple[float | None, ...]:
    if not segment.latitude:
        return (None, None, None, None)
    return (min(segment.latitude), max(segment.latitude),
            min(segment.longitude), max(segment.longitude))


_PG_SCHEMA = """
CREATE EXTENSION IF NOT EXISTS postgis;
CREATE TABLE IF NOT EXISTS fleet_segment (
    arrival BIGSERIAL PRIMARY KEY,
    agency TEXT NOT NULL, truck TEXT NOT NULL, shift TEXT NOT NULL, seq BIGINT NOT NULL,
    end_time DOUBLE PRECISION NOT NULL,
    mu_mean DOUBLE PRECISION,
    received DOUBLE PRECISION NOT NULL,
    geom geometry(LineString, 4326),
    record JSONB NOT NULL,
    UNIQUE (agency, truck, shift, seq)
);
CREATE INDEX IF NOT EXISTS fleet_segment_geog ON fleet_segment USING GIST ((geom::geography));
CREATE INDEX IF NOT EXISTS fleet_segment_time ON fleet_segment (end_time);
"""


class PostgisStore:
    """Segments in PostgreSQL with PostGIS: a LineString per segment, ST_DWithin for `near`.

    A lost connection (a database restart) is opened again on the next call; a call that
    fails raises StoreError, so that the truck keeps the segment and sends it again.
    """

    def __init__(self, dsn: str) -> None:
        try:
            import psycopg
        except ImportError:
            raise StoreError('PostgreSQL needs psycopg: pip install "psycopg[binary]"') from None
        self._psycopg = psycopg
        self._dsn = dsn
        self._lock = threading.Lock()
        self._conn = None
        with self._lock:
            self._run(lambda c: c.execute(_PG_SCHEMA))

    def _run(self, work):
        for attempt in range(2):
            try:
                if self._conn is None or self._conn.closed:
                    self._conn = self._psycopg.connect(self._dsn, autocommit=True,
                                                       connect_timeout=5)
                return work(self._conn)
            except self._psycopg.OperationalError as error:
                self._conn = None
                if attempt == 1:
                    raise StoreError(f'PostgreSQL: {error}') from None
            except self._psycopg.Error as error:
                raise StoreError(f'PostgreSQL: {error}') from None
        raise AssertionError('unreachable')

    def add(self, segment: FleetSegment) -> bool:
        wkt = None
        if len(segment.latitude) >= 2:
            wkt = 'SRID=4326;LINESTRING(' + ','.join(
                f'{lon!r} {lat!r}' for lat, lon in zip(segment.latitude, segment.longitude,
                                                       strict=True)) + ')'
        params = (segment.agency, segment.truck, segment.shift, segment.seq, segment.end_time,
                  _sql_float(segment.mu_mean), time.time(), wkt, encode(segment).decode())
        with self._lock:
            cur = self._run(lambda c: c.execute(
                'INSERT INTO fleet_segment (agency, truck, shift, seq, end_time, mu_mean,'
                ' received, geom, record) VALUES (%s, %s, %s, %s, %s, %s, %s, %s::geometry,'
                ' %s::jsonb)'
                ' ON CONFLICT DO NOTHING', params))
        return cur.rowcount == 1

    def near(self, lat: float, lon: float, radius_m: float,
             newer_than: float) -> list[FleetSegment]:
        with self._lock:
            rows = self._run(lambda c: c.execute(
                'SELECT record::text FROM fleet_segment WHERE end_time > %s AND'
                ' ST_DWithin(geom::geography, ST_SetSRID(ST_MakePoint(%s, %s), 4326)::geography,'
                ' %s) ORDER BY arrival', (newer_than, lon, lat, radius_m)).fetchall())
        # PostGIS measures to the line; the contract is a vertex within the radius
        return [s for s in (decode(r[0].encode()) for r in rows)
                if within(s, lat, lon, radius_m)]

    def segments(self, newer_than: float = -math.inf) -> list[FleetSegment]:
        with self._lock:
            rows = self._run(lambda c: c.execute(
                'SELECT record::text FROM fleet_segment WHERE end_time > %s ORDER BY arrival',
                (_sql_float(newer_than, -1e300),)).fetchall())
        return [decode(r[0].encode()) for r in rows]

    def close(self) -> None:
        with self._lock:
            if self._conn is not None:
                self._conn.close()


def open_store(database: str) -> SegmentStore:
    """`postgresql://...` opens PostGIS, anything else is a SQLite file path."""
    if database.startswith(('postgresql://', 'postgres://')):
        return PostgisStore(database)
    return SqliteStore(database)

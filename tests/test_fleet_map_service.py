"""The district map service over Zenoh, on SQLite and on a PostgreSQL+PostGIS server
started here: idempotent storage, "segments within R of a point, newer than T", bad
records refused with a reason, a database restart losing nothing; and the export."""

from __future__ import annotations

import json
import math
import re
import sqlite3
import subprocess
import time

import pytest
import zenoh

from applicator_control.fleet.district import District, free_tcp_endpoint
from applicator_control.fleet.fleet_map_service import main as map_service_main
from applicator_control.fleet.friction_map import current_map
from applicator_control.fleet.map_service import query_near
from applicator_control.fleet.segment_codec import encode
from applicator_control.fleet.segment_store import PostgisStore, SqliteStore, StoreError
from applicator_control.fleet.uplink import deliver
from applicator_control.fleet.zenoh_config import client_config, zenoh_config

from fleet_helpers import fleet_segment
from node_processes import wait_until
from postgres_server import PostgresServer


@pytest.fixture(scope='module')
def postgres():
    with PostgresServer() as pg:
        yield pg


@pytest.fixture(params=['sqlite', 'postgis'])
def store(request, tmp_path):
    if request.param == 'sqlite':
        s = SqliteStore(tmp_path / 'district.sqlite')
    else:
        pg = request.getfixturevalue('postgres')
        s = PostgisStore(pg.dsn)
        s._run(lambda c: c.execute('TRUNCATE fleet_segment'))
    yield s
    s.close()


@pytest.fixture
def district(store):
    endpoint = free_tcp_endpoint()
    with District(store, 'district', [endpoint]) as d:
        truck = zenoh.open(zenoh_config(client_config([endpoint])))
        assert wait_until(lambda: deliver(truck, fleet_segment('probe', 1, 0.0), 0.5), 10)
        yield d, truck
        truck.close()


def test_stores_once_and_answers_near_queries(district):
    d, truck = district
    now = time.time()
    for seq in range(1, 41):
        mu = 0.2 if seq <= 10 else 0.7
        assert deliver(truck, fleet_segment('plow-7', seq, now - 50 + seq, mu), 2.0)
    assert deliver(truck, fleet_segment('plow-7', 5, now - 45, 0.2), 2.0)   # again: no-op
    assert d.service.duplicates == 1
    stored = [s for s in d.store.segments() if s.truck == 'plow-7']
    assert [s.seq for s in stored] == list(range(1, 41))

    first = fleet_segment('plow-7', 1, 0.0)
    lat, lon = first.latitude[0], first.longitude[0]
    # segment k starts 10 (k-1) m along a straight first leg: 25 m reach segments 1..3
    near = query_near(truck, 'district', lat, lon, 25.0, now - 3600.0)
    assert sorted(s.seq for s in near) == [1, 2, 3]
    newer = query_near(truck, 'district', lat, lon, 25.0, now - 48.5)
    assert sorted(s.seq for s in newer) == [2, 3]
    low = query_near(truck, 'district', lat, lon, 500.0, now - 3600.0, mu_below=0.5)
    assert sorted(s.seq for s in low) == list(range(1, 11))
    assert query_near(truck, 'district', 45.5, -93.0, 100.0, 0.0) == []


def test_bad_records_are_refused_with_a_reason(district):
    d, truck = district
    wrong_key = fleet_segment('plow-7', 2, 0.0)
    replies = list(truck.get('fleet/district/plow-7/segments/shift_2026-12-21/99',
                             payload=encode(wrong_key), timeout=2.0))
    assert 'sent under' in json.loads(replies[0].err.payload.to_bytes())['error']
    replies = list(truck.get('fleet/district/plow-7/segments/s/1', payload=b'{}',
                             timeout=2.0))
    assert 'schema version' in replies[0].err.payload.to_bytes().decode()
    replies = list(truck.get('fleet/district/map/near?lat=1;lon=2', timeout=2.0))
    assert 'radius_m' in replies[0].err.payload.to_bytes().decode()
    assert d.service.refused == 2
    assert [s.truck for s in d.store.segments()] == ['probe']


def test_database_restart_loses_nothing(postgres):
    store = PostgisStore(postgres.dsn)
    store._run(lambda c: c.execute('TRUNCATE fleet_segment'))
    endpoint = free_tcp_endpoint()
    try:
        with District(store, 'district', [endpoint]):
            truck = zenoh.open(zenoh_config(client_config([endpoint])))
            assert wait_until(lambda: deliver(truck, fleet_segment('p', 1, 1.0), 0.5), 10)
            postgres.stop()
            assert not deliver(truck, fleet_segment('p', 2, 2.0), 2.0)   # refused, kept
            with pytest.raises(StoreError):
                store.segments()
            postgres.start()
            assert deliver(truck, fleet_segment('p', 2, 2.0), 5.0)
            truck.close()
        assert [s.seq for s in store.segments()] == [1, 2]
    finally:
        store.close()


def test_export_writes_geojson_and_png(tmp_path, capsys):
    db = tmp_path / 'district.sqlite'
    store = SqliteStore(db)
    now = 1.7e9
    for seq in range(1, 31):
        store.add(fleet_segment('plow-7', seq, now - 60 + seq, 0.2 + seq / 50))
        store.add(fleet_segment('plow-9', seq, now - 30 + seq, 0.3 + seq / 50))
    store.close()
    code = map_service_main(['export', '--database', str(db), '--geojson',
                             str(tmp_path / 'map.geojson'), '--png', str(tmp_path / 'map.png'),
                             '--now', str(now)])
    assert code == 0
    features = json.loads((tmp_path / 'map.geojson').read_text())['features']
    segments = [f for f in features if f['properties']['kind'] == 'segment']
    cells = [f for f in features if f['properties']['kind'] == 'cell']
    assert len(segments) == 60
    assert cells and all(set(c['properties']['trucks']) <= {'plow-7', 'plow-9'} for c in cells)
    # both trucks drove the same 300 m within a minute: each cell merges both
    assert sum(c['properties']['reports'] for c in cells) == 60
    assert all(math.isclose(c['properties']['age_s'], 0.0, abs_tol=1e-6) or
               c['properties']['age_s'] > 0 for c in cells)
    assert (tmp_path / 'map.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert '60 segments' in capsys.readouterr().out


def test_export_writes_a_geopackage_that_gdal_reads(tmp_path):
    """The district map as a GeoPackage: ogrinfo (GDAL) opens both layers with the
    feature counts of the map, and a second export replaces the file."""
    db = tmp_path / 'district.sqlite'
    store = SqliteStore(db)
    now = 1.7e9
    for seq in range(1, 21):
        store.add(fleet_segment('plow-7', seq, now - 60 + seq, 0.2 + seq / 50))
    segments = store.segments(now - 3600.0)
    store.close()
    cells = current_map(segments, now)
    gpkg = tmp_path / 'map.gpkg'
    for _ in range(2):
        assert map_service_main(['export', '--database', str(db), '--gpkg', str(gpkg),
                                 '--now', str(now), '--max-age', '3600']) == 0
    info = subprocess.run(['ogrinfo', '-ro', '-so', '-al', str(gpkg)], capture_output=True,
                          text=True, check=True).stdout
    layers = dict(re.findall(r'Layer name: (\w+)\n.*?Feature Count: (\d+)', info, re.S))
    assert layers == {'fleet_segments': '20', 'friction_cells': str(len(cells))}, info
    assert 'Geometry: Line String' in info and 'Geometry: Point' in info
    assert 'EPSG' in info and '4326' in info
    one = subprocess.run(['ogrinfo', '-ro', str(gpkg), 'fleet_segments', '-where', 'seq = 5'],
                         capture_output=True, text=True, check=True).stdout
    assert 'truck (String) = plow-7' in one and 'mu_mean (Real) = 0.3' in one, one
    assert 'LINESTRING (' in one
    with sqlite3.connect(gpkg) as check:
        assert check.execute('PRAGMA application_id').fetchone()[0] == 0x47504B47
        assert check.execute('SELECT sum(reports) FROM friction_cells').fetchone()[0] == 20


def test_unreachable_database_is_one_clear_error(capsys):
    code = map_service_main(['export', '--database', 'postgresql://x@127.0.0.1:1/none'])
    assert code == 1
    assert 'PostgreSQL' in capsys.readouterr().err

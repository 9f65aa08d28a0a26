"""The record file: a GeoPackage that GDAL's ogrinfo and plain sqlite3 read, appended to
when opened again, and a clear error for a file that is not one."""

from __future__ import annotations

import csv
import math
from pathlib import Path
import resource
import shutil
import sqlite3
import struct
import subprocess

import pytest

from applicator_control.errors import RecordError
from applicator_control.treatment_record.accounting import MaterialAccount
from applicator_control.treatment_record.csv_export import export_csv
from applicator_control.treatment_record.geopackage import SEGMENTS, TreatmentRecord
from applicator_control.treatment_record.segmenter import Flag
from applicator_control.treatment_record.simulated_drive import TreatmentDrive, record_drive

T0 = 1_766_300_000.0
OGRINFO = shutil.which('ogrinfo')
needs_ogrinfo = pytest.mark.skipif(OGRINFO is None, reason='ogrinfo (Debian gdal-bin) missing')


def drive_records(with_fix: bool = True):
    return record_drive(TreatmentDrive(T0, with_fix=with_fix))


@pytest.fixture(scope='module')
def records():
    return drive_records()


@pytest.fixture(scope='module')
def written(tmp_path_factory: pytest.TempPathFactory, records) -> Path:
    path = tmp_path_factory.mktemp('record') / 'shift.gpkg'
    with TreatmentRecord(path) as record:
        run = record.start_run(T0, {'segment_length_m': 10.0})
        for r in records:
            record.append(r, run)
    return path


@pytest.fixture
def shift(written: Path, tmp_path: Path) -> Path:
    """A copy of the drive's record for one test."""
    return Path(shutil.copy(written, tmp_path / 'shift.gpkg'))


@needs_ogrinfo
def test_ogrinfo_reads_the_layer_its_geometry_and_fields(shift: Path, records):
    out = subprocess.run([OGRINFO, '-ro', '-so', '-al', str(shift)], capture_output=True,
                         text=True, check=True, timeout=60)
    assert 'Layer name: treatment_segments' in out.stdout
    assert 'Geometry: Line String' in out.stdout
    assert f'Feature Count: {len(records)}' in out.stdout
    assert 'EPSG' in out.stdout and '4326' in out.stdout
    for field in ('mu_mean: Real', 'material_lb: Real', 'applicator_on: Integer(Boolean)',
                  'start_time: DateTime', 'no_fix: Integer(Boolean)', 'material: String'):
        assert field in out.stdout, field
    assert 'Layer name: treatment_runs' in out.stdout
    assert 'ERROR' not in out.stderr and 'Warning' not in out.stderr, out.stderr
    # the features and their geometry, as WKT
    treated = next(i for i, r in enumerate(records) if r.material_lb > 0) + 1
    out = subprocess.run([OGRINFO, '-ro', '-where', f'fid = {treated}', str(shift), SEGMENTS],
                         capture_output=True, text=True, check=True, timeout=60)
    assert 'LINESTRING (-93.' in out.stdout
    assert 'applicator_on (Integer(Boolean)) = 1' in out.stdout
    lb = float(out.stdout.split('material_lb (Real) = ')[1].split()[0])
    assert lb == pytest.approx(records[treated - 1].material_lb, rel=1e-6)


@needs_ogrinfo
def test_ogrinfo_extent_is_that_of_the_route(shift: Path, records):
    out = subprocess.run([OGRINFO, '-ro', '-so', str(shift), SEGMENTS], capture_output=True,
                         text=True, check=True, timeout=60).stdout
    lats = [p[0] for r in records for p in r.path]
    lons = [p[1] for r in records for p in r.path]
    extent = out.split('Extent: ')[1].splitlines()[0]
    (x0, y0), (x1, y1) = [tuple(map(float, part.strip(' ()').split(',')))
                          for part in extent.split(' - ')]
    assert (x0, y0, x1, y1) == pytest.approx((min(lons), min(lats), max(lons), max(lats)))


def test_plain_sqlite3_reads_it_without_the_project(shift: Path, records):
    db = sqlite3.connect(shift)
    assert db.execute('PRAGMA application_id').fetchone()[0] == 0x47504B47
    assert db.execute("SELECT data_type, srs_id FROM gpkg_contents WHERE table_name = ?",
                      (SEGMENTS,)).fetchone() == ('features', 4326)
    rows = db.execute(f'SELECT geom, length_m, material, material_lb, mu_mean FROM {SEGMENTS} '
                      'ORDER BY fid').fetchall()
    assert len(rows) == len(records)
    pounds = sum(row[3] for row in rows)
    assert pounds == pytest.approx(sum(r.material_lb for r in records))
    geom, length, *_ = rows[5]
    assert geom[:2] == b'GP'
    (srs_id,) = struct.unpack('<i', geom[4:8])
    assert srs_id == 4326
    wkb = geom[8 + 32:]  # flags 0x03: little endian, xy envelope
    kind, count = struct.unpack('<II', wkb[1:9])
    lon, lat = struct.unpack('<2d', wkb[9:25])
    assert kind == 2 and count == len(records[5].path)
    assert (lat, lon) == pytest.approx(records[5].path[0])
    assert length == pytest.approx(records[5].length_m)
    db.close()


def test_read_back_equals_what_was_written(shift: Path, records):
    with TreatmentRecord(shift, read_only=True) as record:
        stored = [s.record for s in record.segments()]
    assert len(stored) == len(records)
    for got, want in zip(stored, records, strict=True):
        assert got.start_time == pytest.approx(want.start_time, abs=1e-3)
        assert got.material_lb == pytest.approx(want.material_lb)
        assert got.flags == want.flags and got.decision == want.decision
        assert len(got.path) == len(want.path)
        for a, b in zip(got.path, want.path, strict=True):
            assert a == pytest.approx(b, abs=1e-12)
        assert math.isnan(got.mu_mean) == math.isnan(want.mu_mean)


def test_opening_again_appends_to_the_shift(shift: Path, records):
    with TreatmentRecord(shift) as record:
        run = record.start_run(T0 + 200.0, {})
        fid = record.append(records[0], run)
        assert run == 2 and fid == len(records) + 1 and record.runs() == 2
        total = MaterialAccount().add_all(s.record for s in record.segments())
    assert total.segments == len(records) + 1


def test_a_write_without_room_fails_with_its_cause_and_the_next_one_with_room_succeeds(
        tmp_path: Path, records):
    """RLIMIT_FSIZE of 4 KB in this process: every write past 4 KB of a file fails, as on
    a full disk (Python ignores SIGXFSZ, so the write returns EFBIG)."""
    path = tmp_path / 'shift.gpkg'
    with TreatmentRecord(path) as record:
        run = record.start_run(T0, {})
        record.append(records[0], run)
        soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, hard))
        try:
            with pytest.raises(sqlite3.OperationalError) as failed:
                record.append(records[1], run)
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        assert 'rollback' not in str(failed.value), 'the cause was hidden'
        assert record.append(records[1], run) == 2
    assert sqlite3.connect(path).execute('PRAGMA quick_check').fetchone() == ('ok',)
    with TreatmentRecord(path, read_only=True) as record:
        assert [s.record.start_time for s in record.segments()] == \
            pytest.approx([r.start_time for r in records[:2]], abs=1e-3)


def test_a_record_without_a_fix_has_null_geometry(tmp_path: Path):
    path = tmp_path / 'nofix.gpkg'
    records = drive_records(with_fix=False)
    with TreatmentRecord(path) as record:
        run = record.start_run(T0, {})
        for r in records:
            record.append(r, run)
    db = sqlite3.connect(path)
    assert db.execute(f'SELECT count(*) FROM {SEGMENTS} WHERE geom IS NULL AND no_fix'
                      ).fetchone()[0] == len(records)
    assert db.execute('SELECT min_x FROM gpkg_contents WHERE table_name = ?',
                      (SEGMENTS,)).fetchone()[0] is None
    db.close()
    if OGRINFO:
        out = subprocess.run([OGRINFO, '-ro', '-so', '-al', str(path)], capture_output=True,
                             text=True, check=True, timeout=60).stdout
        assert f'Feature Count: {len(records)}' in out


def test_csv_export_has_a_row_per_segment(shift: Path, records, tmp_path: Path):
    out = tmp_path / 'shift.csv'
    with TreatmentRecord(shift, read_only=True) as record:
        assert export_csv(record, out) == len(records)
    rows = list(csv.DictReader(out.open(encoding='utf-8')))
    assert len(rows) == len(records)
    assert sum(float(row['material_lb']) for row in rows) == \
        pytest.approx(sum(r.material_lb for r in records))
    treated = next(row for row in rows if float(row['material_lb']) > 0)
    assert treated['applicator_on'] == '1' and treated['material']
    assert treated['wkt'].startswith('LINESTRING (-93.')
    assert float(treated['start_lat']) == pytest.approx(44.97, abs=0.02)
    assert rows[0]['decision'] in ('LOW', 'HIGH', 'UNKNOWN')
    slow = next(row for row in rows if float(row['speed_mps']) < 1.0)  # the stop
    assert int(slow['flags']) & Flag.ESTIMATE_INVALID and slow['estimate_invalid'] == '1'


@pytest.mark.parametrize(('content', 'expected'), [
    (b'name,mu\nroad,0.3\n', 'not a readable GeoPackage'),
    (b'\x00' * 4096, 'not a readable GeoPackage'),
])
def test_a_foreign_file_is_refused_with_one_line(tmp_path: Path, content: bytes, expected: str):
    path = tmp_path / 'foreign.gpkg'
    path.write_bytes(content)
    with pytest.raises(RecordError, match=expected) as error:
        TreatmentRecord(path)
    assert '\n' not in str(error.value)
    assert path.read_bytes() == content  # left as it was


def test_another_sqlite_or_geopackage_is_refused(tmp_path: Path):
    plain = tmp_path / 'plain.sqlite'
    sqlite3.connect(plain).execute('CREATE TABLE t (x)').connection.commit()
    with pytest.raises(RecordError, match='not a GeoPackage'):
        TreatmentRecord(plain)
    other = tmp_path / 'other.gpkg'
    db = sqlite3.connect(other)
    db.execute('PRAGMA application_id = 1196444487')
    db.execute('CREATE TABLE roads (fid INTEGER PRIMARY KEY)')
    db.commit()
    db.close()
    with pytest.raises(RecordError, match='without a treatment record'):
        TreatmentRecord(other)


def test_a_damaged_file_is_refused(shift: Path):
    data = bytearray(shift.read_bytes())
    page = 4096
    data[3 * page:6 * page] = b'\xa5' * (3 * page)  # overwrite pages in the middle
    shift.write_bytes(bytes(data))
    with pytest.raises(RecordError, match=r'damaged|not a readable') as error:
        with TreatmentRecord(shift, read_only=True) as record:
            list(record.segments())
    assert '\n' not in str(error.value)


def test_a_missing_file_is_not_created_when_reading(tmp_path: Path):
    with pytest.raises(RecordError, match='no such file'):
        TreatmentRecord(tmp_path / 'absent.gpkg', read_only=True)
    assert not (tmp_path / 'absent.gpkg').exists()

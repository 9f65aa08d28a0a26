"""treatment_logger_node over DDS on a simulated drive: the record's totals equal the
drive's truth, a SIGKILL loses at most the open segment and a restart appends, a full disk
loses nothing, a foreign file stops it with one line; and the installed shift_report reads
what it wrote."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
import resource
import shutil
import signal
import sqlite3
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_runner import latest_values
import pytest
from selenium.webdriver.common.by import By
from treatment_feed import DriveFeed

from applicator_control.treatment_logger_node import SEGMENT_QOS, TOTALS_QOS
from applicator_control.treatment_record.simulated_drive import (
    Event,
    TreatmentDrive,
    record_drive,
)
from friction_msgs.msg import MaterialTotals, TreatmentSegment
from snowplow_runtime.units import METRES_PER_MILE

from cab_browser import chromium
from node_processes import executable, finish, interrupt, start
from topic_probe import TopicProbe

SPEEDUP = 10.0
"""Data time per wall time of the fed drive (the logger only reads the stamps)."""
CHUNK_S = 10.0
"""s of data sent before waiting for the logger to catch up: a logger starved of CPU on a
loaded machine must not fall further behind than its input queue holds."""
SEGMENT_M = 10.0
SAMPLE_M = 18.0 / 400.0


def logger(record: Path, *args: str):
    return start('applicator_control', 'treatment_logger_node', '--ros-args',
                 '-p', f'record_file:={record}', *args)


@pytest.fixture
def probe():
    with TopicProbe('treatment_probe') as p:
        p.record('/treatment/segment', TreatmentSegment, SEGMENT_QOS)
        p.record('/diagnostics', DiagnosticArray, 50)
        yield p


def wait_joined(probe: TopicProbe, feed: DriveFeed, proc,
                besides: set[bytes] = frozenset()) -> None:
    def ready() -> bool:
        assert proc.poll() is None, finish(proc)[1]
        return feed.matched(besides)
    assert probe.wait_for(ready, 30), 'the logger never subscribed to its inputs'
    time.sleep(0.5)  # let the logger match the probe's publishers too


def wait_caught_up(probe: TopicProbe, road_m: float) -> None:
    """Wait until the logger has published segments up to `road_m` (less than one)."""
    def caught_up() -> bool:
        published = probe.messages('/treatment/segment')
        return bool(published) and \
            road_m - (published[-1].start_distance + published[-1].length) < SEGMENT_M
    assert probe.wait_for(caught_up, 60), 'the logger did not take every sample'


def send(probe: TopicProbe, feed: DriveFeed, drive: TreatmentDrive, events: list[Event],
         odometer_offset_m: float = 0.0,
         taken: Callable[[float], None] | None = None) -> None:
    """Send `events` in chunks, each once the logger has caught up with the last: has
    published its segments, or `taken(last sample stamp of the chunk)` returned."""
    start = min(e.stamp for e in events)
    end = max(e.stamp for e in events)
    while start <= end:
        chunk = [e for e in events if start <= e.stamp < start + CHUNK_S]
        feed.send(chunk, SPEEDUP)
        samples = [e for e in chunk if e.kind == 'samples']
        if samples:
            last = max(e.stamp + (len(e.values['speed']) - 1) / 400.0 for e in samples)
            first = min(e.stamp for e in events if e.kind == 'samples')
            if taken is not None:
                taken(last)
            else:
                wait_caught_up(probe, odometer_offset_m + drive.distance(last - drive.t0)
                               - drive.distance(first - drive.t0))
        start += CHUNK_S


def rows(path: Path, sql: str) -> list[tuple]:
    db = sqlite3.connect(f'file:{path}?mode=ro', uri=True)
    try:
        return db.execute(sql).fetchall()
    finally:
        db.close()


def latched_totals() -> MaterialTotals:
    """The totals as a subscriber arriving now sees them (transient local)."""
    with TopicProbe('totals_probe') as late:
        late.record('/treatment/material', MaterialTotals, TOTALS_QOS)
        assert late.wait_for(lambda: late.messages('/treatment/material'), 15)
        return late.messages('/treatment/material')[-1]


@dataclass
class Run:
    """One drive through the logger: its file and what it published."""

    record: Path
    drive: TreatmentDrive
    segments: list[TreatmentSegment]
    totals: MaterialTotals
    status: dict[str, str]
    exit: tuple[int, str]


@pytest.fixture(scope='module')
def run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    record = tmp_path_factory.mktemp('drive') / 'shift.gpkg'
    drive = TreatmentDrive(time.time() - 200.0, laps=1)
    with TopicProbe('treatment_probe') as probe:
        probe.record('/treatment/segment', TreatmentSegment, SEGMENT_QOS)
        probe.record('/diagnostics', DiagnosticArray, 50)
        proc = logger(record)
        try:
            feed = DriveFeed(probe)
            wait_joined(probe, feed, proc)
            send(probe, feed, drive, list(drive.events()))
            totals = latched_totals()
            status = latest_values(probe.messages('/diagnostics'), 'treatment_logger_node')
        finally:
            exit_code = interrupt(proc)
        # the open segment, written on the way out, is published too
        probe.wait_for(lambda: len(probe.messages('/treatment/segment')) == rows(
            record, 'SELECT count(*) FROM treatment_segments')[0][0], 5)
        return Run(record, drive, probe.messages('/treatment/segment'), totals, status,
                   exit_code)


def test_the_record_of_a_drive_equals_its_truth(run: Run):
    code, out = run.exit
    assert code == 0, out
    assert 'Traceback' not in out, out
    drive, record = run.drive, run.record
    (distance, pounds, segments), = rows(
        record, 'SELECT sum(length_m), sum(material_lb), count(*) FROM treatment_segments')
    assert distance == pytest.approx(drive.distance(drive.duration_s), rel=1e-3)
    assert rows(record, 'SELECT count(*) FROM treatment_segments WHERE sample_gap') == [(0,)]
    edges = 2 * len(drive.spreading)
    truth = drive.true_pounds()
    by_material = dict(rows(record, "SELECT material, sum(material_lb) FROM treatment_segments "
                                    "WHERE material != '' GROUP BY material"))
    assert set(by_material) == set(truth)
    for material, lb in truth.items():
        # each relay edge placed to within one sample (18 m/s, 600 lb/lane-mile at most)
        tolerance = edges * SAMPLE_M * 600.0 / METRES_PER_MILE
        assert by_material[material] == pytest.approx(lb, abs=tolerance), material
    # every finished segment was published after it was written
    assert [m.segment_id for m in run.segments] == list(range(1, segments + 1))
    assert sum(m.material_placed for m in run.segments) == pytest.approx(pounds)
    assert all(len(m.latitude) >= 2 and m.flags & TreatmentSegment.FLAG_NO_FIX == 0
               for m in run.segments if m.length > 1.0)
    # the latched totals and /diagnostics, before the last (open) segment was written
    assert pounds - 5.0 < run.totals.total_placed <= pounds + 1e-9
    assert run.totals.segments in (segments - 1, segments)
    assert dict(zip(run.totals.materials, run.totals.placed, strict=True)) == \
        pytest.approx({m: by_material[m] for m in run.totals.materials}, abs=5.0)
    assert float(run.status['total_lb']) == pytest.approx(run.totals.total_placed, abs=0.1)


def test_a_killed_logger_loses_at_most_one_segment_and_a_restart_appends(probe,
                                                                         tmp_path: Path):
    record = tmp_path / 'shift.gpkg'
    drive = TreatmentDrive(time.time() - 400.0, laps=1)
    events = list(drive.events())
    half = drive.t0 + drive.duration_s / 2
    first = [e for e in events if e.stamp < half]
    second = [e for e in events if e.stamp >= half + 1.0]  # a second of the drive missed
    proc = logger(record)
    feed = DriveFeed(probe)
    try:
        wait_joined(probe, feed, proc)
        send(probe, feed, drive, first)
        last_sample = max(e.stamp + (len(e.values['speed']) - 1) / 400.0 for e in first
                          if e.kind == 'samples')
        wait_caught_up(probe, drive.distance(last_sample - drive.t0))
        time.sleep(0.5)  # the open segment has all the samples sent
        killed = feed.readers()
        proc.send_signal(signal.SIGKILL)
        code, _ = finish(proc)
    finally:
        if proc.poll() is None:
            interrupt(proc)
    assert code == -signal.SIGKILL
    (end, count), = rows(record, 'SELECT max(start_distance_m + length_m), count(*) '
                                 'FROM treatment_segments')
    lost_m = drive.distance(last_sample - drive.t0) - end
    assert -1e-6 < lost_m < SEGMENT_M + SAMPLE_M, 'more than the open segment was lost'
    assert rows(record, 'PRAGMA quick_check') == [('ok',)]
    assert count == len(probe.messages('/treatment/segment'))
    if shutil.which('ogrinfo'):
        out = subprocess.run(['ogrinfo', '-ro', '-so', '-al', str(record)], capture_output=True,
                             text=True, check=True, timeout=60).stdout
        assert f'Feature Count: {count}' in out

    proc = logger(record)
    try:
        restored = latched_totals()
        assert restored.segments == count
        assert restored.distance == pytest.approx(end)
        wait_joined(probe, feed, proc, besides=killed)
        send(probe, feed, drive, second, odometer_offset_m=end)
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    runs = rows(record, 'SELECT run, count(*), min(fid), max(fid), min(start_distance_m) '
                        'FROM treatment_segments GROUP BY run ORDER BY run')
    assert [r[0] for r in runs] == [1, 2]
    assert runs[1][2] == runs[0][3] + 1                       # fids continue
    assert runs[1][4] == pytest.approx(end)                   # so does the odometer
    assert rows(record, 'SELECT count(*) FROM treatment_runs') == [(2,)]
    # everything but the open segment at the kill and the second not sent is recorded
    (distance,), = rows(record, 'SELECT sum(length_m) FROM treatment_segments')
    unsent = drive.distance(half + 1.0 - drive.t0) - drive.distance(last_sample - drive.t0)
    truth = drive.distance(drive.duration_s) - unsent
    assert truth - SEGMENT_M - 1.0 < distance <= truth + 1.0


def file_size_limit(proc, limit: int) -> None:
    """Set the soft limit of the process's largest writable file (RLIMIT_FSIZE, bytes)."""
    value = 'unlimited' if limit == resource.RLIM_INFINITY else str(limit)
    subprocess.run(['prlimit', f'--pid={proc.pid}', f'--fsize={value}:'], check=True,
                   timeout=10)


def test_a_full_disk_loses_no_segment_and_the_record_goes_on_when_there_is_room(
        probe, tmp_path: Path):
    """While no write to the file can succeed (RLIMIT_FSIZE of 4 KB: the journal and every
    page past 4 KB fail, as on a disk with no room) the finished segments wait in memory,
    /diagnostics says ERROR; once there is room they are all written, in order."""
    if not shutil.which('prlimit'):
        pytest.skip('prlimit (util-linux) is not installed')
    record = tmp_path / 'shift.gpkg'
    drive = TreatmentDrive(time.time() - 400.0, laps=1)
    events = list(drive.events())
    third = drive.duration_s / 3
    parts = [[e for e in events if drive.t0 + k * third <= e.stamp < drive.t0 + (k + 1) * third]
             for k in range(3)]
    # no log file: the limit would stop it too
    proc = logger(record, '--disable-external-lib-logs')
    feed = DriveFeed(probe)

    def status() -> dict[str, str]:
        return latest_values(probe.messages('/diagnostics'), 'treatment_logger_node')

    try:
        wait_joined(probe, feed, proc)
        send(probe, feed, drive, parts[0])
        time.sleep(0.5)
        before = len(probe.messages('/treatment/segment'))
        file_size_limit(proc, 4096)
        full_from = len(probe.messages('/diagnostics'))
        ends = [r.end_time for r in record_drive(drive)]  # the same segmenter, offline

        def kept(last_sample: float) -> None:
            """Wait until the logger holds, unwritten, all but one of the segments that
            ended before `last_sample`."""
            finished = sum(end < last_sample for end in ends) - before
            assert probe.wait_for(
                lambda: int(status().get('pending_segments', 0)) >= finished - 1, 60), \
                f'the logger did not keep the segments: {status()}'

        send(probe, feed, drive, parts[1], taken=kept)
        full = [s for a in probe.messages('/diagnostics')[full_from:] for s in a.status
                if s.name.startswith('treatment_logger_node')]
        assert any(s.level == DiagnosticStatus.ERROR
                   and s.message.startswith('cannot write the record') for s in full), full
        assert len(probe.messages('/treatment/segment')) == before, 'published, not written'
        file_size_limit(proc, resource.getrlimit(resource.RLIMIT_FSIZE)[0])  # inherited
        send(probe, feed, drive, parts[2],
             odometer_offset_m=drive.distance(2 * third))
        assert probe.wait_for(lambda: status().get('pending_segments') == '0'
                              and status().get('total_lb') is not None, 10), status()
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    assert out.count('cannot write') == 1, out
    said = out.split('cannot write ')[1].splitlines()[0]
    assert 'disk I/O error' in said and 'MB free on its disk' in said, said
    assert 'is written again' in out, out
    assert rows(record, 'PRAGMA quick_check') == [('ok',)]
    (distance, count, first, last), = rows(
        record, 'SELECT sum(length_m), count(*), min(fid), max(fid) FROM treatment_segments')
    assert distance == pytest.approx(drive.distance(drive.duration_s), rel=1e-3)
    assert (first, last) == (1, count)
    assert rows(record, 'SELECT count(*) FROM treatment_runs') == [(1,)]
    # the open segment, written on the way out, is published too
    probe.wait_for(lambda: len(probe.messages('/treatment/segment')) == count, 5)
    assert [m.segment_id for m in probe.messages('/treatment/segment')] == \
        list(range(1, count + 1))


def test_a_foreign_record_file_stops_the_logger_with_one_line(tmp_path: Path):
    foreign = tmp_path / 'notes.gpkg'
    foreign.write_text('shift notes, not a GeoPackage\n')
    code, out = finish(logger(foreign), timeout=60)
    assert code == 1, out
    assert 'not a readable GeoPackage' in out and 'Traceback' not in out, out
    assert foreign.read_text() == 'shift notes, not a GeoPackage\n'


def test_shift_report_prints_totals_and_writes_the_map_and_csv(run: Run, tmp_path: Path):
    tool = executable('applicator_control', 'shift_report')
    help_text = subprocess.run([str(tool), '--help'], capture_output=True, text=True,
                               check=True, timeout=60).stdout
    assert '--csv' in help_text
    png, csv = tmp_path / 'map.png', tmp_path / 'shift.csv'
    result = subprocess.run([str(tool), str(run.record), '--png', str(png), '--csv', str(csv)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    printed = float(result.stdout.split('material placed')[1].split('lb')[0])
    assert printed == pytest.approx(sum(m.material_placed for m in run.segments), abs=0.1)
    assert 'lane-miles' in result.stdout and 'below 15 °F' in result.stdout
    assert png.stat().st_size > 20_000 and png.read_bytes()[:4] == b'\x89PNG'
    assert len(csv.read_text().splitlines()) == len(run.segments) + 1
    damaged = tmp_path / 'damaged.gpkg'
    damaged.write_bytes(b'SQLite format 3\x00' + b'\xff' * 2000)
    result = subprocess.run([str(tool), str(damaged)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 1
    assert result.stderr.count('\n') == 1 and 'shift_report: error:' in result.stderr


def test_the_html_report_of_the_record_opens_in_chromium_with_the_network_off(run: Run,
                                                                             tmp_path: Path):
    tool = executable('applicator_control', 'shift_report')
    png, html = tmp_path / 'map.png', tmp_path / 'shift.html'
    result = subprocess.run([str(tool), str(run.record), '--png', str(png), '--html', str(html)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    width = int.from_bytes(png.read_bytes()[16:20], 'big')  # the PNG's IHDR
    with chromium(1280, 900) as driver:
        driver.execute_cdp_cmd('Network.enable', {})
        driver.execute_cdp_cmd('Network.emulateNetworkConditions', {
            'offline': True, 'latency': 0, 'downloadThroughput': 0, 'uploadThroughput': 0})
        driver.get(html.as_uri())
        shown = driver.execute_script(
            "const img = document.getElementById('map');"
            "return [img.complete, img.naturalWidth,"
            " document.querySelectorAll('#stretches tbody tr').length,"
            " performance.getEntriesByType('resource').map(e => e.name)];")
        text = driver.find_element(By.ID, 'totals').text
    assert shown[:2] == [True, width], 'the map did not load from the page itself'
    assert shown[2] == len(run.drive.spreading), 'not a row per ON stretch of the drive'
    assert shown[3] == [], f'the page fetched {shown[3]}'
    assert 'material placed' in text

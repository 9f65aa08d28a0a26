"""gpsd as the GNSS source: a real gpsd fed by gpsfake (Debian's gpsd, gpsd-clients),
started and stopped by the test; the link alone, then gnss_node over DDS."""

from __future__ import annotations

from collections.abc import Iterator
import datetime as dt
import math
import os
from pathlib import Path
import shutil
import signal
import socket
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from graph_runner import latest_status
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import NavSatFix, NavSatStatus

from daq_driver.gnss_sim import GnssRoute, nmea_sentences
from daq_driver.gpsd_client import GpsdLink, GpsdParser
from daq_driver.nmea_parsing import Fix
from daq_driver.vehicle_bus_sim import TruckProfile

from node_processes import interrupt, start
from topic_probe import TopicProbe

START = dt.datetime(2026, 12, 21, 20, 0, tzinfo=dt.UTC)
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


@pytest.fixture
def gpsfake(tmp_path: Path) -> Iterator[int]:
    """gpsd on a free port, fed by gpsfake with 120 epochs of a route (about 11 s, once)."""
    if shutil.which('gpsfake') is None or not Path('/usr/sbin/gpsd').exists():
        pytest.skip('gpsd and gpsfake are not installed (Debian: gpsd, gpsd-clients)')
    profile = TruckProfile(np.array([0.0, 100.0]), np.full(2, 10.0), np.zeros(2))
    route = GnssRoute(profile, start_course_deg=90.0)
    log = tmp_path / 'route.nmea'
    log.write_bytes(b''.join(b''.join(nmea_sentences(
        route.at(float(t), START + dt.timedelta(seconds=t)))) for t in range(120)))
    port = free_port()
    env = {**os.environ, 'PATH': f'/usr/sbin:{os.environ.get("PATH", "")}'}
    proc = subprocess.Popen(['gpsfake', '-q', '-1', '-c', '0.03', '-P', str(port), str(log)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                            start_new_session=True)
    try:
        yield port
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_a_real_gpsd_fed_by_gpsfake(gpsfake: int) -> None:
    link, parser = GpsdLink(port=gpsfake, retry_s=0.2), GpsdParser()
    fixes: list[Fix] = []
    deadline = time.monotonic() + 20.0
    while len(fixes) < 5 and time.monotonic() < deadline:
        fixes += [e for e in parser.feed(link.read_available(), time.monotonic())
                  if isinstance(e, Fix)]
        time.sleep(0.01)
    assert len(fixes) >= 5, (link.last_error, parser.counters)
    assert link.counters.connects == 1
    for fix in fixes:
        assert fix.latitude_deg == pytest.approx(44.9778, abs=1e-6)
        assert -93.2651 < fix.longitude_deg < -93.2600     # heading east at 10 m/s
        if fix.quality == 3:                 # a 3D fix; a 2D one has no altitude (NaN)
            assert fix.altitude_m == pytest.approx(230.0)
        else:
            assert math.isnan(fix.altitude_m)
    assert any(fix.quality == 3 for fix in fixes)
    assert parser.counters.malformed == 0
    link.close()


def test_no_gpsd_is_a_reported_error_and_retried() -> None:
    link = GpsdLink(port=free_port(), retry_s=0.05)
    assert link.read_available() == b'' and not link.connected
    assert 'cannot connect to gpsd' in link.last_error
    time.sleep(0.06)
    link.read_available()
    assert link.counters.connect_failures == 2


def test_gnss_node_on_gpsd(gpsfake: int) -> None:
    with TopicProbe('gpsd_probe') as probe:
        probe.record('/gnss/fix', NavSatFix, DEEP)
        probe.record('/gnss/vel', TwistStamped, DEEP)
        probe.record('/diagnostics', DiagnosticArray, 10)
        proc = start('daq_driver', 'gnss_node', '--ros-args', '-p', 'source:=gpsd', '-p',
                     f'gpsd.port:={gpsfake}', '-p', 'diagnostics_period_s:=0.2',
                     '-p', 'fix_timeout_s:=0.5')
        try:
            assert probe.wait_for(lambda: sum(
                f.status.status == NavSatStatus.STATUS_FIX
                for f in probe.messages('/gnss/fix')) >= 3, 30)
            # gpsfake plays the log once, then gpsd goes away: quiet, then disconnected
            assert probe.wait_for(lambda: (s := latest_status(
                probe.messages('/diagnostics'), 'gnss_node')) is not None
                and s.level == DiagnosticStatus.ERROR, 30)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    fixes = [f for f in probe.messages('/gnss/fix')
             if f.status.status != NavSatStatus.STATUS_NO_FIX]
    assert all(f.latitude == pytest.approx(44.9778, abs=1e-6) for f in fixes)
    assert all(f.position_covariance_type == NavSatFix.COVARIANCE_TYPE_APPROXIMATED
               for f in fixes)
    speeds = [math.hypot(v.twist.linear.x, v.twist.linear.y)
              for v in probe.messages('/gnss/vel')]
    assert speeds and all(s == pytest.approx(10.0, abs=0.01) for s in speeds)

"""gnss_node over DDS, reading the simulated receiver on a real pseudo-terminal."""

from __future__ import annotations

import datetime as dt
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from graph_runner import latest_status, latest_values
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import NavSatFix, NavSatStatus, TimeReference

from daq_driver.gnss_sim import GnssRoute, SimulatedReceiver
from daq_driver.vehicle_bus_sim import TruckProfile

from node_processes import interrupt, start
from topic_probe import TopicProbe

DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
START = dt.datetime(2026, 12, 21, 7, 0, tzinfo=dt.UTC)


@pytest.fixture
def probe():
    with TopicProbe('gnss_probe') as p:
        p.record('/gnss/fix', NavSatFix, DEEP)
        p.record('/gnss/vel', TwistStamped, DEEP)
        p.record('/gnss/time_reference', TimeReference, DEEP)
        p.record('/diagnostics', DiagnosticArray, 10)
        yield p


def status(probe: TopicProbe) -> DiagnosticStatus | None:
    return latest_status(probe.messages('/diagnostics'), 'gnss_node')


def has_status(probe: TopicProbe, level: bytes, text: str) -> bool:
    s = status(probe)
    return s is not None and s.level == level and text in s.message


def receiver(port: str) -> SimulatedReceiver:
    profile = TruckProfile(np.array([0.0, 600.0]), np.full(2, 13.4), np.zeros(2))
    return SimulatedReceiver(GnssRoute(profile, start_course_deg=90.0), rate_hz=10.0,
                             link_path=port, start_utc=START, seed=5)


def gnss(*params: str):
    args = ['--ros-args', '-p', 'simulate:=false', '-p', 'diagnostics_period_s:=0.2',
            '-p', 'fix_timeout_s:=0.5', '-p', 'rejected_window_s:=1.0']
    for param in params:
        args += ['-p', param]
    return start('daq_driver', 'gnss_node', *args)


def test_fix_velocity_and_time_then_bad_checksums_no_fix_and_silence(probe, tmp_path):
    port = str(tmp_path / 'ttyGNSS')
    with receiver(port) as sim:
        proc = gnss(f'port:={port}')
        try:
            assert probe.wait_for(lambda: len(probe.messages('/gnss/fix')) >= 5
                                  and probe.messages('/gnss/time_reference'), 30)
            assert probe.wait_for(lambda: has_status(probe, DiagnosticStatus.OK, 'fix'), 5)
            sim.set_corrupt_ratio(0.3)
            assert probe.wait_for(lambda: int(latest_values(
                probe.messages('/diagnostics'), 'gnss_node')['bad_checksum']) >= 10, 10)
            assert probe.wait_for(lambda: has_status(probe, DiagnosticStatus.WARN, 'bad checksum'),
                                  5)
            sim.set_corrupt_ratio(0.0)
            good = len(probe.messages('/gnss/fix'))
            sim.set_fix(False)
            assert probe.wait_for(lambda: has_status(probe, DiagnosticStatus.ERROR, 'no fix'), 5)
            assert probe.wait_for(lambda: probe.messages('/gnss/fix')[-1].status.status
                                  == NavSatStatus.STATUS_NO_FIX, 5)
            sim.set_fix(True)
            assert probe.wait_for(lambda: has_status(probe, DiagnosticStatus.OK, 'fix'), 5)
            sim.set_silent(True)
            assert probe.wait_for(lambda: has_status(
                probe, DiagnosticStatus.ERROR, 'receiver quiet'), 5)
            quiet_fixes = len(probe.messages('/gnss/fix'))
            assert probe.wait_for(lambda: len(probe.messages('/gnss/fix')) > quiet_fixes, 3)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    fixes = probe.messages('/gnss/fix')
    positions = [f for f in fixes if f.status.status != NavSatStatus.STATUS_NO_FIX]
    assert len(positions) >= good
    for fix in positions:                           # a fix is always a sound position
        assert fix.status.status == NavSatStatus.STATUS_FIX
        assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_APPROXIMATED
        assert fix.position_covariance[0] == pytest.approx((0.9 * 4.0) ** 2)
        assert 44.97 < fix.latitude < 44.98 and -93.27 < fix.longitude < -93.0
        assert fix.altitude == pytest.approx(230.0)
    for fix in fixes:
        if fix.status.status == NavSatStatus.STATUS_NO_FIX:
            assert math.isnan(fix.latitude) and math.isnan(fix.longitude)
            assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN
    for vel in probe.messages('/gnss/vel'):         # course 90 deg: due east
        assert vel.twist.linear.x == pytest.approx(13.4, abs=0.01)
        assert vel.twist.linear.y == pytest.approx(0.0, abs=0.01)
    first = probe.messages('/gnss/time_reference')[0]
    assert START.timestamp() <= first.time_ref.sec < START.timestamp() + 60
    assert first.source == 'gnss'


def test_simulated_receiver_of_the_node(probe):
    proc = start('daq_driver', 'gnss_node', '--ros-args', '-p', 'sim.rate_hz:=5.0')
    try:
        assert probe.wait_for(lambda: len(probe.messages('/gnss/fix')) >= 3
                              and probe.messages('/gnss/vel'), 30)
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    speeds = [math.hypot(v.twist.linear.x, v.twist.linear.y)
              for v in probe.messages('/gnss/vel')]
    assert all(s == pytest.approx(30 * 0.44704, abs=0.02) for s in speeds)   # skid pad, 30 mph
    assert all(f.status.status == NavSatStatus.STATUS_FIX for f in probe.messages('/gnss/fix'))

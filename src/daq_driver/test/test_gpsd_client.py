"""gpsd's TPV reports parsed into GNSS events (a real gpsd: tests/test_gpsd_source.py)."""

from __future__ import annotations

import datetime as dt
import math

import pytest

from daq_driver.gpsd_client import GpsdParser
from daq_driver.nmea_parsing import Fix, NoFix, UtcTime, Velocity

TPV = (b'{"class":"TPV","device":"/dev/pts/4","mode":3,"time":"2026-12-21T20:00:10.000Z",'
       b'"ept":0.005,"lat":44.977800000,"lon":-93.263728333,"altHAE":230.0000,'
       b'"altMSL":260.0000,"track":90.0000,"speed":10.001,"geoidSep":-30.000,"eph":17.100}\r\n')
START = dt.datetime(2026, 12, 21, 20, 0, tzinfo=dt.UTC)


def test_tpv_reports_become_events() -> None:
    parser = GpsdParser()
    version = b'{"class":"VERSION","release":"3.22","proto_major":3,"proto_minor":14}\r\n'
    events = parser.feed(version + TPV[:40], 1.0) + parser.feed(TPV[40:], 2.0)
    fix, velocity, utc = events
    assert isinstance(fix, Fix) and fix.receive_time_s == 2.0
    assert (fix.latitude_deg, fix.longitude_deg, fix.altitude_m) == (
        44.9778, -93.263728333, 230.0)
    assert fix.status == 0 and fix.position_covariance[0] == pytest.approx(17.1 ** 2)
    assert fix.position_covariance[8] == pytest.approx((2 * 17.1) ** 2)
    assert isinstance(velocity, Velocity) and velocity.speed_mps == 10.001
    assert velocity.course_rad == pytest.approx(math.pi / 2)
    assert isinstance(utc, UtcTime) and utc.utc == START + dt.timedelta(seconds=10)
    assert (parser.counters.reports_ok, parser.counters.other_reports) == (1, 1)


def test_no_fix_and_garbage() -> None:
    parser = GpsdParser()
    events = parser.feed(b'{"class":"TPV","mode":1}\n{"class":"TPV","mode":3}\n'
                         b'{not json\n[1,2]\n{"class":"TPV","mode":2,"lat":"x","lon":1}\n', 0.0)
    assert [type(e) for e in events] == [NoFix]
    assert parser.counters.malformed == 4 and parser.counters.no_fix == 1

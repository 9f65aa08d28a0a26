"""NMEA parsing: recorded-style GGA/RMC/VTG, SI units, covariance, and what is refused."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest

from daq_driver.gnss_sim import Epoch, GnssRoute, nmea_sentences
from daq_driver.nmea_parsing import KNOT_MPS, Fix, NmeaParser, NoFix, UtcTime, Velocity
from daq_driver.vehicle_bus_sim import TruckProfile

# The classic examples of the NMEA 0183 references (a receiver near Munich, 1994).
GGA = b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n'
RMC = b'$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n'
VTG = b'$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n'


def nmea(body: str) -> bytes:
    """A sentence with its checksum (XOR of the characters between $ and *)."""
    checksum = 0
    for char in body:
        checksum ^= ord(char)
    return f'${body}*{checksum:02X}\r\n'.encode()


GGA_NO_FIX = nmea('GPGGA,123520,,,,,0,00,,,M,,M,,')
RMC_VOID = nmea('GPRMC,123520,V,,,,,,,230394,,,N')
VTG_VOID = nmea('GPVTG,,T,,M,,N,,K,N')


def test_recorded_sentences_in_si_units() -> None:
    parser = NmeaParser()
    fix, velocity, utc, vtg = parser.feed(GGA + RMC + VTG, 5.0)
    assert isinstance(fix, Fix) and fix.receive_time_s == 5.0
    assert fix.latitude_deg == pytest.approx(48 + 7.038 / 60)
    assert fix.longitude_deg == pytest.approx(11 + 31.0 / 60)
    assert fix.altitude_m == pytest.approx(545.4 + 46.9)        # above the ellipsoid
    assert (fix.status, fix.quality, fix.satellites, fix.hdop) == (0, 1, 8, 0.9)
    assert fix.position_covariance[0] == pytest.approx((0.9 * 4.0) ** 2)
    assert fix.position_covariance[8] == pytest.approx((2 * 0.9 * 4.0) ** 2)
    assert isinstance(velocity, Velocity)
    assert velocity.speed_mps == pytest.approx(22.4 * 1852 / 3600)
    assert velocity.course_rad == pytest.approx(math.radians(84.4))
    assert isinstance(utc, UtcTime)
    assert utc.utc == dt.datetime(1994, 3, 23, 12, 35, 19, tzinfo=dt.UTC)
    assert isinstance(vtg, Velocity) and vtg.speed_mps == pytest.approx(10.2 / 3.6)
    assert parser.counters.sentences_ok == 3


def test_sentences_split_across_reads_and_other_talkers() -> None:
    parser = NmeaParser()
    data = GGA.replace(b'$GP', b'$GN').replace(b'*47', b'*59') + RMC
    events = []
    for i in range(0, len(data), 7):
        events += parser.feed(data[i:i + 7], float(i))
    assert [type(e) for e in events] == [Fix, Velocity, UtcTime]
    assert parser.counters.bad_checksum == 0


def test_bad_checksums_and_garbage_yield_nothing() -> None:
    parser = NmeaParser()
    bad = GGA.replace(b'*47', b'*48')
    no_checksum = GGA.replace(b'*47', b'')
    unreadable = nmea('GPGGA,123519,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,')
    events = parser.feed(bad + no_checksum + b'\x00\xffnoise\r\n' + unreadable
                         + nmea('GPZZZ,1,2,3') + nmea('GPGSA,A,3,,,,,,,,,,,,,1.0,0.9,0.5')
                         + b'x' * 300, 0.0)
    assert events == []
    c = parser.counters
    assert (c.bad_checksum, c.sentences_ok, c.unsupported) == (2, 0, 1)
    assert c.malformed == 4       # no $, unreadable GGA, unknown type, the endless line


def test_no_fix_is_never_a_position() -> None:
    parser = NmeaParser()
    events = parser.feed(GGA_NO_FIX + RMC_VOID + VTG_VOID, 0.0)
    assert [(type(e), e.sentence) for e in events] == [
        (NoFix, 'GGA'), (NoFix, 'RMC'), (NoFix, 'VTG')]
    assert parser.counters.no_fix == 3


@pytest.mark.parametrize('quality', [1, 2, 4, 5, 9])
def test_fix_qualities_map_to_a_status(quality: int) -> None:
    epoch = Epoch(dt.datetime(2026, 1, 5, 8, 0, tzinfo=dt.UTC), 44.9, -93.2, 5.0, 0.3)
    gga = nmea_sentences(epoch)[0].decode().split('*')[0][1:].split(',')
    gga[6] = str(quality)
    (fix,) = NmeaParser().feed(nmea(','.join(gga)), 0.0)
    assert fix.status == {1: 0, 2: 1, 4: 2, 5: 2, 9: 2}[quality]


def test_simulated_receiver_sentences_round_trip() -> None:
    profile = TruckProfile(np.array([0.0, 60.0]), np.array([10.0, 10.0]), np.array([0.05, 0.05]))
    route = GnssRoute(profile, start_course_deg=90.0)
    start = dt.datetime(2026, 12, 21, 6, 30, tzinfo=dt.UTC)
    parser = NmeaParser()
    previous = None
    for t in range(0, 60, 5):
        epoch = route.at(float(t), start + dt.timedelta(seconds=t))
        fix, velocity, utc, _ = parser.feed(b''.join(nmea_sentences(epoch)), float(t))
        assert fix.latitude_deg == pytest.approx(epoch.latitude_deg, abs=1e-6)
        assert fix.longitude_deg == pytest.approx(epoch.longitude_deg, abs=1e-6)
        assert velocity.speed_mps == pytest.approx(10.0, abs=0.01 * KNOT_MPS)
        assert utc.utc == epoch.utc
        if previous is not None:   # turning left at 0.05 rad/s: the course decreases
            step = (previous - velocity.course_rad) % (2 * math.pi)
            assert step == pytest.approx(0.25, abs=0.01)
        previous = velocity.course_rad
    assert parser.counters.bad_checksum == parser.counters.malformed == 0

"""NMEA over a real pseudo-terminal through the serial link: recorded sentences, the
simulated receiver's bad checksums, loss of fix and silence."""

from __future__ import annotations

from collections.abc import Callable
import datetime as dt
import os
import time
import tty

import numpy as np
import pytest

from daq_driver.gnss_sim import GnssRoute, SimulatedReceiver
from daq_driver.nmea_parsing import Event, Fix, NmeaParser, NoFix, Velocity
from daq_driver.vehicle_bus_sim import TruckProfile
from roadwatch_driver.errors import PortNotFoundError
from roadwatch_driver.serial_link import SerialLink, SerialLinkConfig
from roadwatch_driver.staleness import FreshnessTracker

RECORDED = (b'$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n'
            b'$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n'
            b'$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48\r\n')


def link(port: str) -> SerialLink:
    return SerialLink(SerialLinkConfig(port=port, baudrate=4800, read_timeout_s=0.02,
                                       device='the GNSS receiver'))


def read_until(serial: SerialLink, parser: NmeaParser, done: Callable[[list[Event]], bool],
               timeout_s: float = 5.0) -> list[Event]:
    events: list[Event] = []
    deadline = time.monotonic() + timeout_s
    while not done(events) and time.monotonic() < deadline:
        events += parser.feed(serial.read_available(), time.monotonic())
    return events


def route() -> GnssRoute:
    profile = TruckProfile(np.array([0.0, 600.0]), np.full(2, 13.4), np.zeros(2))
    return GnssRoute(profile, start_course_deg=45.0)


def test_recorded_sentences_through_a_pty() -> None:
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        with link(os.ttyname(slave)) as serial:
            serial.open()
            os.write(master, RECORDED[:50])                # a sentence cut between writes
            os.write(master, RECORDED[50:])
            parser = NmeaParser()
            events = read_until(serial, parser, lambda e: len(e) >= 4)
    finally:
        os.close(master)
        os.close(slave)
    assert [type(e) for e in events][:2] == [Fix, Velocity]
    assert events[0].latitude_deg == pytest.approx(48.1173)
    assert parser.counters.sentences_ok == 3 and parser.counters.bad_checksum == 0


def test_simulated_receiver_bad_checksums_no_fix_and_silence(tmp_path) -> None:
    port = str(tmp_path / 'ttyGNSS')
    start = dt.datetime(2026, 12, 21, 7, 0, tzinfo=dt.UTC)
    with SimulatedReceiver(route(), rate_hz=20.0, link_path=port, start_utc=start,
                           seed=3) as receiver, link(port) as serial:
        parser = NmeaParser()
        tracker = FreshnessTracker(0.3)
        first = read_until(serial, parser, lambda e: sum(isinstance(x, Fix) for x in e) >= 3)
        fixes = [e for e in first if isinstance(e, Fix)]
        assert len(fixes) >= 3 and all(f.latitude_deg > 44.97 for f in fixes)
        speeds = [e.speed_mps for e in first if isinstance(e, Velocity)]
        assert speeds and all(v == pytest.approx(13.4, abs=0.01) for v in speeds)

        receiver.set_corrupt_ratio(0.5)
        before = parser.counters.sentences_ok
        corrupted = read_until(serial, parser, lambda e: parser.counters.bad_checksum >= 20)
        assert parser.counters.bad_checksum >= 20
        assert parser.counters.sentences_ok > before          # the intact ones still count
        assert all(not isinstance(e, Fix) or e.latitude_deg > 44.97 for e in corrupted)
        receiver.set_corrupt_ratio(0.0)

        receiver.set_fix(False)
        lost = read_until(serial, parser, lambda e: sum(isinstance(x, NoFix) for x in e) >= 6)
        tail = lost[lost.index(next(e for e in lost if isinstance(e, NoFix))):]
        assert tail and not any(isinstance(e, Fix | Velocity) for e in tail)
        receiver.set_fix(True)

        for event in read_until(serial, parser, lambda e: len(e) >= 3):
            tracker.update(event.receive_time_s)
        assert tracker.is_fresh(time.monotonic())
        receiver.set_silent(True)
        read_until(serial, parser, lambda e: False, timeout_s=0.1)     # drain what is in flight
        assert read_until(serial, parser, lambda e: False, timeout_s=0.5) == []
        assert not tracker.is_fresh(time.monotonic()) and serial.connected


def test_missing_port_names_the_receiver(tmp_path) -> None:
    with pytest.raises(PortNotFoundError, match='the GNSS receiver'):
        link(str(tmp_path / 'absent')).open()

"""gpsd as the GNSS source: its JSON protocol over TCP, into the NMEA parser's events.

`GpsdLink` connects to gpsd (default 127.0.0.1:2947), asks for reports with
`?WATCH={"enable":true,"json":true}` and hands over the bytes received, reconnecting with
a fixed backoff; it never blocks longer than its timeout and never raises on a lost
connection. `GpsdParser` turns TPV reports into the `Fix`, `NoFix`, `Velocity` and
`UtcTime` events of `nmea_parsing`: mode 2/3 is a fix (status from gpsd's `status`),
position variances epx^2, epy^2, epv^2 where gpsd gives them, else from eph as
nmea_navsat_driver does with HDOP (vertical twice the horizontal).
"""

from __future__ import annotations

from dataclasses import dataclass
import datetime as dt
import json
import math
import socket
import time

from daq_driver.nmea_parsing import Event, Fix, NoFix, UtcTime, Velocity

WATCH = b'?WATCH={"enable":true,"json":true};\n'
# gpsd TPV status -> sensor_msgs/NavSatStatus status (0 FIX, 1 SBAS_FIX, 2 GBAS_FIX)
GPSD_STATUS = {2: 1, 3: 2, 4: 2}


@dataclass
class GpsdCounters:
    reports_ok: int = 0
    malformed: int = 0
    other_reports: int = 0
    no_fix: int = 0


@dataclass
class GpsdLinkCounters:
    connects: int = 0
    disconnects: int = 0
    connect_failures: int = 0
    bytes_read: int = 0


def _number(report: dict, key: str) -> float:
    value = report.get(key)
    return float(value) if isinstance(value, (int, float)) else math.nan


class GpsdParser:
    """Feed the bytes gpsd sends; get the events of the complete TPV reports."""

    def __init__(self) -> None:
        self.counters = GpsdCounters()
        self._buffer = b''

    def feed(self, data: bytes, receive_time_s: float) -> list[Event]:
        self._buffer += data
        *lines, self._buffer = self._buffer.split(b'\n')
        events: list[Event] = []
        for line in lines:
            if line.strip():
                events += self.parse_report(line, receive_time_s)
        return events

    def parse_report(self, line: bytes, t: float) -> list[Event]:
        try:
            report = json.loads(line)
            if not isinstance(report, dict):
                raise ValueError('not a JSON object')
            events = self._events(report, t)
        except (ValueError, TypeError, OverflowError):
            self.counters.malformed += 1
            return []
        if events is None:
            self.counters.other_reports += 1
            return []
        self.counters.reports_ok += 1
        self.counters.no_fix += sum(isinstance(e, NoFix) for e in events)
        return events

    @staticmethod
    def _events(report: dict, t: float) -> list[Event] | None:
        if report.get('class') != 'TPV':
            return None
        if report.get('mode', 0) < 2:
            return [NoFix(t, 'TPV')]
        latitude, longitude = _number(report, 'lat'), _number(report, 'lon')
        if not (-90 <= latitude <= 90 and -180 <= longitude <= 180):
            raise ValueError('a fix without a position')
        altitude = _number(report, 'altHAE')
        eph = _number(report, 'eph')
        ex, ey, ev = (_number(report, k) for k in ('epx', 'epy', 'epv'))
        if not (math.isfinite(ex) and math.isfinite(ey)):
            ex = ey = eph
        if not math.isfinite(ev):
            ev = 2.0 * eph
        covariance = (ex ** 2, 0.0, 0.0, 0.0, ey ** 2, 0.0, 0.0, 0.0, ev ** 2)
        events: list[Event] = [Fix(t, latitude, longitude, altitude,
                                   GPSD_STATUS.get(report.get('status'), 0),
                                   int(report['mode']), 0, math.nan, covariance)]
        speed = _number(report, 'speed')
        if math.isfinite(speed) and speed >= 0.0:
            track = _number(report, 'track')
            events.append(Velocity(t, speed, math.radians(track)))
        if isinstance(report.get('time'), str):
            events.append(UtcTime(t, dt.datetime.fromisoformat(
                report['time'].replace('Z', '+00:00'))))
        return events


class GpsdLink:
    """A TCP connection to gpsd that reconnects every `retry_s` while it is down."""

    def __init__(self, host: str = '127.0.0.1', port: int = 2947, timeout_s: float = 0.0,
                 retry_s: float = 1.0) -> None:
        self.host, self.port, self.timeout_s, self.retry_s = host, port, timeout_s, retry_s
        self.counters = GpsdLinkCounters()
        self.last_error: str | None = None
        self._socket: socket.socket | None = None
        self._next_attempt_s = -math.inf

    @property
    def connected(self) -> bool:
        return self._socket is not None

    def read_available(self) -> bytes:
        """Bytes received (b'' while none or disconnected); reconnects when due."""
        if self._socket is None and not self._connect():
            return b''
        try:
            data = self._socket.recv(65536)
        except (BlockingIOError, TimeoutError):
            return b''
        except OSError as error:
            self._drop(f'gpsd {self.host}:{self.port} failed: {error}')
            return b''
        if not data:
            self._drop(f'gpsd {self.host}:{self.port} closed the connection')
            return b''
        self.counters.bytes_read += len(data)
        return data

    def _connect(self) -> bool:
        if time.monotonic() < self._next_attempt_s:
            return False
        try:
            sock = socket.create_connection((self.host, self.port), timeout=1.0)
            sock.sendall(WATCH)
            sock.settimeout(self.timeout_s)
        except OSError as error:
            self.counters.connect_failures += 1
            self.last_error = f'cannot connect to gpsd at {self.host}:{self.port}: {error}'
            self._next_attempt_s = time.monotonic() + self.retry_s
            return False
        self._socket = sock
        self.counters.connects += 1
        self.last_error = None
        return True

    def _drop(self, reason: str) -> None:
        self.close()
        self.counters.disconnects += 1
        self.last_error = reason
        self._next_attempt_s = time.monotonic() + self.retry_s

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = None

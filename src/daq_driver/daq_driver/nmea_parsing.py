"""NMEA 0183 from a GNSS receiver -> fixes, velocities and UTC time (no rclpy).

Bytes are split into sentences and parsed with pynmea2, checksum required. GGA gives the
position (status and covariance as nmea_navsat_driver maps them: the fix quality's
expected position error times HDOP, COVARIANCE_TYPE_APPROXIMATED), RMC the speed and
course over ground and the UTC date and time, VTG the speed and course. Units are SI at
parse time (knots and km/h -> m/s, degrees of course -> rad). A sentence with a bad
checksum or unreadable fields is counted and yields nothing; a receiver without a fix
yields `NoFix`, never a position.
"""

from __future__ import annotations

from dataclasses import dataclass
import datetime as dt
import math

import pynmea2

KNOT_MPS = 1852.0 / 3600.0
MAX_LINE_BYTES = 255
"""Longer than any NMEA sentence (82 characters by the standard): discarded as garbage."""

# GGA fix quality -> (sensor_msgs/NavSatStatus status, expected position error in m).
# Status values: -1 NO_FIX, 0 FIX, 1 SBAS_FIX, 2 GBAS_FIX; errors of nmea_navsat_driver.
FIX_QUALITIES: dict[int, tuple[int, float]] = {
    1: (0, 4.0),      # GPS (SPS)
    2: (1, 0.1),      # differential
    4: (2, 0.02),     # RTK fixed
    5: (2, 4.0),      # RTK float
    9: (2, 3.0),      # WAAS
}


@dataclass(frozen=True)
class Fix:
    """A position from GGA; position_covariance is ENU (m^2), row-major 3x3."""

    receive_time_s: float
    latitude_deg: float
    longitude_deg: float
    altitude_m: float           # above the WGS 84 ellipsoid (MSL + geoid separation)
    status: int                 # NavSatStatus STATUS_*
    quality: int                # GGA fix quality
    satellites: int
    hdop: float
    position_covariance: tuple[float, ...]


@dataclass(frozen=True)
class NoFix:
    """The receiver reports no valid position (GGA quality 0, RMC status V, VTG mode N)."""

    receive_time_s: float
    sentence: str


@dataclass(frozen=True)
class Velocity:
    """Speed and course over ground (course: clockwise from true north, rad)."""

    receive_time_s: float
    speed_mps: float
    course_rad: float           # NaN when the receiver gives none (e.g. at rest)


@dataclass(frozen=True)
class UtcTime:
    """The receiver's UTC time of the fix (RMC)."""

    receive_time_s: float
    utc: dt.datetime


Event = Fix | NoFix | Velocity | UtcTime


@dataclass
class NmeaCounters:
    sentences_ok: int = 0
    bad_checksum: int = 0
    malformed: int = 0
    unsupported: int = 0
    no_fix: int = 0


def _course(value: float | None) -> float:
    return math.nan if value is None or value == '' else math.radians(float(value))


class NmeaParser:
    """Feed bytes as they arrive; get the events of the complete sentences in them."""

    def __init__(self) -> None:
        self.counters = NmeaCounters()
        self._buffer = b''

    def feed(self, data: bytes, receive_time_s: float) -> list[Event]:
        self._buffer += data
        *lines, self._buffer = self._buffer.split(b'\n')
        if len(self._buffer) > MAX_LINE_BYTES:
            self._buffer = b''
            self.counters.malformed += 1
        events: list[Event] = []
        for line in lines:
            text = line.strip(b'\r\x00 ').decode('ascii', errors='replace')
            if text:
                events += self.parse_sentence(text, receive_time_s)
        return events

    def parse_sentence(self, text: str, receive_time_s: float) -> list[Event]:
        """The events of one sentence (without its line ending)."""
        start = text.find('$')
        if start < 0:
            self.counters.malformed += 1
            return []
        try:
            msg = pynmea2.parse(text[start:], check=True)
        except pynmea2.ChecksumError:
            self.counters.bad_checksum += 1
            return []
        except (pynmea2.ParseError, ValueError, TypeError, AttributeError):
            self.counters.malformed += 1
            return []
        try:
            events = self._events(msg, receive_time_s)
        except (ValueError, TypeError, AttributeError, ArithmeticError):
            self.counters.malformed += 1
            return []
        if events is None:
            self.counters.unsupported += 1
            return []
        self.counters.sentences_ok += 1
        self.counters.no_fix += sum(isinstance(e, NoFix) for e in events)
        return events

    @staticmethod
    def _events(msg: pynmea2.NMEASentence, t: float) -> list[Event] | None:
        if isinstance(msg, pynmea2.GGA):
            quality = int(msg.gps_qual or 0)
            if quality not in FIX_QUALITIES:
                return [NoFix(t, 'GGA')]
            status, error_m = FIX_QUALITIES[quality]
            hdop = float(msg.horizontal_dil)
            latitude, longitude = float(msg.latitude), float(msg.longitude)
            if not (hdop > 0 and -90 <= latitude <= 90 and -180 <= longitude <= 180):
                raise ValueError('position or HDOP out of range')
            altitude = float(msg.altitude) + float(msg.geo_sep or 0.0)
            horizontal = (hdop * error_m) ** 2
            covariance = (horizontal, 0.0, 0.0, 0.0, horizontal, 0.0,
                          0.0, 0.0, (2.0 * hdop * error_m) ** 2)
            return [Fix(t, latitude, longitude, altitude, status, quality,
                        int(msg.num_sats or 0), hdop, covariance)]
        if isinstance(msg, pynmea2.RMC):
            if msg.status != 'A':
                return [NoFix(t, 'RMC')]
            speed = float(msg.spd_over_grnd) * KNOT_MPS
            if not (math.isfinite(speed) and speed >= 0):
                raise ValueError('speed out of range')
            events: list[Event] = [Velocity(t, speed, _course(msg.true_course))]
            if msg.datestamp is not None and msg.timestamp is not None:
                events.append(UtcTime(t, msg.datetime))
            return events
        if isinstance(msg, pynmea2.VTG):
            if getattr(msg, 'faa_mode', '') == 'N' or msg.spd_over_grnd_kmph is None:
                return [NoFix(t, 'VTG')]
            speed = float(msg.spd_over_grnd_kmph) / 3.6
            if not (math.isfinite(speed) and speed >= 0):
                raise ValueError('speed out of range')
            return [Velocity(t, speed, _course(msg.true_track))]
        return None

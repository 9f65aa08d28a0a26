"""A simulated GNSS receiver: NMEA 0183 (GGA, RMC, VTG) for a route, written to a pty.

`GnssRoute` dead-reckons a `TruckProfile` (speed, yaw rate) from a start position and
course into latitude, longitude and course over ground. `nmea_sentences` encodes one
epoch (pure). `SimulatedReceiver` writes an epoch every 1/rate_hz s to the master side
of a raw pseudo-terminal, which a driver opens as its serial port (optionally through a
stable symlink); it can lose its fix, go quiet, or corrupt checksums.
"""

from __future__ import annotations

from dataclasses import dataclass
import datetime as dt
import functools
import math
import os
import random
import threading
import time
import tty

import numpy as np

from daq_driver.nmea_parsing import KNOT_MPS
from daq_driver.vehicle_bus_sim import TruckProfile

EARTH_RADIUS_M = 6_371_000.0


@dataclass(frozen=True)
class Epoch:
    """What the receiver outputs at one time."""

    utc: dt.datetime
    latitude_deg: float
    longitude_deg: float
    speed_mps: float
    course_rad: float           # clockwise from true north
    fix: bool = True
    altitude_msl_m: float = 260.0
    geoid_separation_m: float = -30.0
    hdop: float = 0.9
    satellites: int = 9


class GnssRoute:
    """Position and course over ground of a truck driving `profile` (flat earth)."""

    def __init__(self, profile: TruckProfile, start_latitude_deg: float = 44.9778,
                 start_longitude_deg: float = -93.2650, start_course_deg: float = 0.0,
                 step_s: float = 0.05) -> None:
        t = np.arange(0.0, profile.duration_s + step_s, step_s)
        speed = np.interp(t, profile.times_s, profile.speeds_mps)
        yaw = np.interp(t, profile.times_s, profile.yaw_rates_rps)
        # a positive (left) yaw rate turns the course counter-clockwise
        course = math.radians(start_course_deg) - np.concatenate(([0.0], np.cumsum(
            0.5 * (yaw[1:] + yaw[:-1]) * step_s)))
        north = np.concatenate(([0.0], np.cumsum(speed[:-1] * np.cos(course[:-1]) * step_s)))
        east = np.concatenate(([0.0], np.cumsum(speed[:-1] * np.sin(course[:-1]) * step_s)))
        lat0 = math.radians(start_latitude_deg)
        self._t = t
        self._speed = speed
        self._course = np.mod(course, 2 * math.pi)
        self._lat = start_latitude_deg + np.degrees(north / EARTH_RADIUS_M)
        self._lon = start_longitude_deg + np.degrees(east / (EARTH_RADIUS_M * math.cos(lat0)))

    def at(self, t_s: float, utc: dt.datetime) -> Epoch:
        i = int(np.clip(round(t_s / (self._t[1] - self._t[0])), 0, len(self._t) - 1))
        return Epoch(utc, float(self._lat[i]), float(self._lon[i]), float(self._speed[i]),
                     float(self._course[i]))


def _sentence(body: str) -> bytes:
    checksum = functools.reduce(lambda a, c: a ^ ord(c), body, 0)
    return f'${body}*{checksum:02X}\r\n'.encode('ascii')


def _angle(value_deg: float, width: int, hemispheres: str) -> str:
    degrees, minutes = divmod(abs(value_deg) * 60.0, 60.0)
    hemisphere = hemispheres[0] if value_deg >= 0 else hemispheres[1]
    return f'{int(degrees):0{width}d}{minutes:07.4f},{hemisphere}'


def nmea_sentences(epoch: Epoch) -> list[bytes]:
    """GGA, RMC and VTG of one epoch, each with its checksum and CR LF."""
    hms = epoch.utc.strftime('%H%M%S.') + f'{epoch.utc.microsecond // 10000:02d}'
    if not epoch.fix:
        return [_sentence(f'GPGGA,{hms},,,,,0,00,99.99,,,,,,'),
                _sentence(f'GPRMC,{hms},V,,,,,,,{epoch.utc:%d%m%y},,,N'),
                _sentence('GPVTG,,T,,M,,N,,K,N')]
    position = (f'{_angle(epoch.latitude_deg, 2, "NS")},'
                f'{_angle(epoch.longitude_deg, 3, "EW")}')
    knots = epoch.speed_mps / KNOT_MPS
    course = math.degrees(epoch.course_rad)
    return [
        _sentence(f'GPGGA,{hms},{position},1,{epoch.satellites:02d},{epoch.hdop:.1f},'
                  f'{epoch.altitude_msl_m:.1f},M,{epoch.geoid_separation_m:.1f},M,,'),
        _sentence(f'GPRMC,{hms},A,{position},{knots:.2f},{course:.1f},'
                  f'{epoch.utc:%d%m%y},,,A'),
        _sentence(f'GPVTG,{course:.1f},T,,M,{knots:.2f},N,{epoch.speed_mps * 3.6:.2f},K,A'),
    ]


class SimulatedReceiver:
    """Writes a route's NMEA to a pty at `rate_hz`; thread-safe controls."""

    def __init__(self, route: GnssRoute, rate_hz: float = 1.0, link_path: str | None = None,
                 start_utc: dt.datetime | None = None, seed: int | None = None) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f'rate_hz must be > 0, got {rate_hz}')
        self.route, self.rate_hz, self.link_path = route, rate_hz, link_path
        self.start_utc = start_utc or dt.datetime.now(dt.UTC)
        self.epochs_sent = 0
        self._fix, self._silent, self._corrupt = True, False, 0.0
        self._rng = random.Random(seed)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._fds = (master, slave)
        self.slave_path = os.ttyname(slave)
        if link_path is not None:
            if os.path.lexists(link_path):
                os.unlink(link_path)
            os.symlink(self.slave_path, link_path)
        self._thread = threading.Thread(target=self._run, name='gnss-simulator', daemon=True)

    @property
    def device_path(self) -> str:
        return self.link_path or self.slave_path

    def set_fix(self, fix: bool) -> None:
        with self._lock:
            self._fix = fix

    def set_silent(self, silent: bool) -> None:
        with self._lock:
            self._silent = silent

    def set_corrupt_ratio(self, ratio: float) -> None:
        """Share of sentences sent with a wrong checksum."""
        with self._lock:
            self._corrupt = ratio

    def __enter__(self) -> SimulatedReceiver:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        if self.link_path is not None and os.path.islink(self.link_path):
            os.unlink(self.link_path)
        for fd in self._fds:
            os.close(fd)

    def _run(self) -> None:
        t0 = time.monotonic()
        k = 0
        while not self._stop.wait(max(0.0, t0 + k / self.rate_hz - time.monotonic())):
            self._write(k / self.rate_hz)
            k += 1

    def _write(self, t_s: float) -> None:
        utc = self.start_utc + dt.timedelta(seconds=t_s)
        with self._lock:
            if self._silent:
                return
            epoch = self.route.at(t_s, utc)
            if not self._fix:
                epoch = Epoch(utc, math.nan, math.nan, math.nan, math.nan, fix=False)
            data = b''
            for sentence in nmea_sentences(epoch):
                if self._rng.random() < self._corrupt:
                    sentence = sentence[:-4] + (b'00' if sentence[-4:-2] != b'00' else b'11') \
                        + b'\r\n'
                data += sentence
        try:
            os.write(self._fds[0], data)
            self.epochs_sent += 1
        except OSError:
            pass   # the pty buffer is full: nobody reads, as with a real port

"""RS-232 link to the RoadWatch sensor with automatic reconnect (report §3.1).

``SerialLink.read_available`` never blocks longer than ``read_timeout_s`` and never
raises on port trouble: a vanished port (``SerialException``/``OSError`` on read, or the
device node gone) closes the link, counts a disconnect and schedules re-opening with
exponential backoff on later calls. ``open`` is the only call that raises, with a clear
message, e.g. when the device node does not exist. pyserial flushes the input buffer on
every open, so bytes queued while nobody listened are never stamped as fresh.
"""

from collections.abc import Callable
from dataclasses import dataclass
import errno
import math
import os
import time
from typing import Self

import serial

from .errors import ConfigError, PortNotFoundError, SerialLinkError


@dataclass(frozen=True)
class SerialLinkConfig:
    """Port settings (8N1) and timing, all times in seconds."""

    port: str
    baudrate: int = 9600
    read_timeout_s: float = 0.05
    reconnect_initial_s: float = 0.25
    reconnect_max_s: float = 4.0
    max_read_bytes: int = 4096
    exclusive: bool = True
    device: str = "the RoadWatch sensor"   # named in the error of a missing port

    def __post_init__(self) -> None:
        if not isinstance(self.port, str) or not self.port:
            raise ConfigError(f"port must be a non-empty path, got {self.port!r}")
        for name in ("baudrate", "max_read_bytes"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
                raise ConfigError(f"{name} must be a positive integer, got {value!r}")
        for name in ("read_timeout_s", "reconnect_initial_s", "reconnect_max_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0.0:
                raise ConfigError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.reconnect_max_s < self.reconnect_initial_s:
            raise ConfigError("reconnect_max_s must be >= reconnect_initial_s")


@dataclass
class SerialLinkCounters:
    """``connects`` counts every successful open, ``reconnects`` those after a disconnect."""

    connects: int = 0
    reconnects: int = 0
    disconnects: int = 0
    open_failures: int = 0
    bytes_read: int = 0


class SerialLink:
    """Owns one pyserial port; ``clock`` (monotonic seconds) times the reconnect backoff."""

    def __init__(self, config: SerialLinkConfig,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.config = config
        self.counters = SerialLinkCounters()
        self.last_error: str | None = None
        self._clock = clock
        self._port: serial.Serial | None = None
        self._backoff_s = config.reconnect_initial_s
        self._next_attempt_s = -math.inf

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def connected(self) -> bool:
        return self._port is not None

    @property
    def next_attempt_s(self) -> float:
        """Clock time from which ``read_available`` tries to open the port again."""
        return self._next_attempt_s

    def open(self) -> None:
        """Open the port now (no-op if open); raise ``PortNotFoundError``/``SerialLinkError``.

        A failure also schedules the next automatic attempt of ``read_available``.
        """
        if self._port is not None:
            return
        try:
            self._port = self._open_port()
        except SerialLinkError as exc:
            self.counters.open_failures += 1
            self.last_error = str(exc)
            self._next_attempt_s = self._clock() + self._backoff_s
            self._backoff_s = min(2.0 * self._backoff_s, self.config.reconnect_max_s)
            raise
        if self.counters.disconnects:
            self.counters.reconnects += 1
        self.counters.connects += 1
        self.last_error = None
        self._backoff_s = self.config.reconnect_initial_s

    def read_available(self) -> bytes:
        """Bytes received so far (waits at most ``read_timeout_s`` for the first one).

        Returns ``b""`` while disconnected; re-opening is attempted once the backoff
        has expired. Check ``connected``, ``last_error`` and ``counters`` for status.
        """
        if self._port is None:
            if self._clock() < self._next_attempt_s:
                return b""
            try:
                self.open()
            except SerialLinkError:
                return b""
        port = self._port
        try:
            size = max(1, min(port.in_waiting, self.config.max_read_bytes))
            data = port.read(size)
        except (serial.SerialException, OSError) as exc:
            self._drop(f"serial port {self.config.port!r} failed: {exc}")
            return b""
        if not data and not os.path.exists(self.config.port):
            self._drop(f"serial port {self.config.port!r} disappeared")
            return b""
        self.counters.bytes_read += len(data)
        return data

    def close(self) -> None:
        """Close the port (not counted as a disconnect); ``read_available`` re-opens it."""
        if self._port is not None:
            self._close_quietly(self._port)
            self._port = None

    def _open_port(self) -> serial.Serial:
        path = self.config.port
        if not os.path.exists(path):
            raise PortNotFoundError(
                f"serial port {path!r} does not exist: check the 'port' setting and that "
                f"{self.config.device} (or its USB-serial adapter) is connected")
        try:
            return serial.Serial(
                port=path, baudrate=self.config.baudrate, bytesize=serial.EIGHTBITS,
                parity=serial.PARITY_NONE, stopbits=serial.STOPBITS_ONE,
                timeout=self.config.read_timeout_s, exclusive=self.config.exclusive)
        except (serial.SerialException, OSError, ValueError) as exc:
            if getattr(exc, "errno", None) == errno.ENOENT:
                raise PortNotFoundError(f"serial port {path!r} vanished while opening") from exc
            raise SerialLinkError(f"cannot open serial port {path!r}: {exc}") from exc

    def _drop(self, reason: str) -> None:
        if self._port is not None:
            self._close_quietly(self._port)
            self._port = None
        self.counters.disconnects += 1
        self.last_error = reason
        self._backoff_s = self.config.reconnect_initial_s
        self._next_attempt_s = self._clock() + self._backoff_s

    @staticmethod
    def _close_quietly(port: serial.Serial) -> None:
        try:
            port.close()
        except (serial.SerialException, OSError):
            pass  # the device is already gone; nothing left to release

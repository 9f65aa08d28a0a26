"""RoadWatch sensor simulator on a pseudo-terminal (report §3.1).

``RoadWatchSimulator`` opens a pty pair in raw mode and writes RoadWatch frames to the
master side at ``rate_hz``; the driver opens the slave side (or a stable symlink to it)
with pyserial exactly as it would open the real RS-232 port. Temperatures can be changed
while running, a share of the frames can be corrupted (``corrupt``), the sensor can fall
silent, and ``vanish``/``reappear`` simulate the port disappearing
(symlink removed, pty closed) and coming back on a new pty.

Run ``python -m roadwatch_driver.simulator --link /tmp/roadwatch`` for the CLI.
"""

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math
import os
import random
import signal
import threading
import time
import tty
from types import FrameType
from typing import Self

from snowplow_runtime.units import fahrenheit_to_celsius

from .errors import ConfigError, RoadWatchError, SimulatorError
from .faults import corrupt_frame
from .frame import encode

DEFAULT_RATE_HZ = 2.0
DEFAULT_AIR_TEMPERATURE_F = 20.0
DEFAULT_PAVEMENT_TEMPERATURE_F = 12.0
_STOP_POLL_S = 0.05


@dataclass
class SimulatorCounters:
    """``frames_dropped``: not (fully) written because the pty buffer was full or closed."""

    frames_sent: int = 0
    frames_corrupted: int = 0
    frames_dropped: int = 0
    ptys_opened: int = 0


class RoadWatchSimulator:
    """Writes RoadWatch frames to a pty; all public methods are thread-safe."""

    def __init__(self, rate_hz: float = DEFAULT_RATE_HZ,
                 air_temperature_c: float = fahrenheit_to_celsius(DEFAULT_AIR_TEMPERATURE_F),
                 pavement_temperature_c: float = fahrenheit_to_celsius(
                     DEFAULT_PAVEMENT_TEMPERATURE_F),
                 corrupt_ratio: float = 0.0, link_path: str | None = None,
                 seed: int | None = None,
                 corrupt: Callable[[bytes, random.Random], bytes] = corrupt_frame) -> None:
        if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)) \
                or not math.isfinite(rate_hz) or rate_hz <= 0.0:
            raise ConfigError(f"rate_hz must be a finite number > 0, got {rate_hz!r}")
        if not 0.0 <= corrupt_ratio <= 1.0:
            raise ConfigError(f"corrupt_ratio must be within 0..1, got {corrupt_ratio!r}")
        self.rate_hz = float(rate_hz)
        self.corrupt_ratio = float(corrupt_ratio)
        self._corrupt = corrupt
        self.link_path = link_path
        self.counters = SimulatorCounters()
        self._rng = random.Random(seed)
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._master_fd: int | None = None
        self._slave_fd: int | None = None
        self._slave_path: str | None = None
        self._silent = False
        self._frame = b""
        self._temperatures_c = (0.0, 0.0)
        self.set_temperatures(air_temperature_c, pavement_temperature_c)

    def __enter__(self) -> Self:
        self.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    @property
    def slave_path(self) -> str | None:
        """Current pty slave device (``/dev/pts/N``), ``None`` while vanished or stopped."""
        return self._slave_path

    @property
    def device_path(self) -> str | None:
        """Path the driver should open: the symlink if configured, else the slave."""
        return self.link_path if self.link_path is not None else self._slave_path

    @property
    def temperatures_c(self) -> tuple[float, float]:
        """(air, pavement) temperatures in °C currently sent."""
        with self._lock:
            return self._temperatures_c

    def set_temperatures(self, air_temperature_c: float | None = None,
                         pavement_temperature_c: float | None = None) -> None:
        """Change the sent temperatures (°C); ``None`` keeps a value. Raises ``EncodeError``."""
        with self._lock:
            air, pavement = self._temperatures_c
            air = air if air_temperature_c is None else air_temperature_c
            pavement = pavement if pavement_temperature_c is None else pavement_temperature_c
            self._frame = encode(air, pavement)
            self._temperatures_c = (air, pavement)

    def set_silent(self, silent: bool) -> None:
        """Stop (``True``) or resume (``False``) sending frames; the port stays open."""
        with self._lock:
            self._silent = silent

    def start(self) -> None:
        """Open the pty (and symlink) and start the writer thread."""
        if self._thread is not None:
            raise SimulatorError("simulator already started")
        with self._lock:
            self._open_pty()
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="roadwatch-simulator",
                                        daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the writer thread, close the pty and remove the symlink."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        with self._lock:
            self._close_pty()

    def vanish(self) -> None:
        """Simulate the port disappearing: remove the symlink and close the pty."""
        with self._lock:
            if self._master_fd is None:
                raise SimulatorError("cannot vanish: the port is not present")
            self._close_pty()

    def reappear(self) -> None:
        """Simulate the port coming back: a new pty, the symlink pointing to it."""
        with self._lock:
            if self._thread is None or self._master_fd is not None:
                raise SimulatorError("cannot reappear: the simulator is stopped or present")
            self._open_pty()

    def _open_pty(self) -> None:
        master_fd, slave_fd = os.openpty()
        tty.setraw(slave_fd)
        os.set_blocking(master_fd, False)
        self._master_fd, self._slave_fd = master_fd, slave_fd
        self._slave_path = os.ttyname(slave_fd)
        self.counters.ptys_opened += 1
        if self.link_path is not None:
            temporary = f"{self.link_path}.{os.getpid()}.tmp"
            os.symlink(self._slave_path, temporary)
            os.replace(temporary, self.link_path)

    def _close_pty(self) -> None:
        if self.link_path is not None and os.path.islink(self.link_path):
            os.unlink(self.link_path)
        for fd in (self._master_fd, self._slave_fd):
            if fd is not None:
                os.close(fd)
        self._master_fd = self._slave_fd = self._slave_path = None

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        next_time = time.monotonic()
        while not self._stop.wait(max(0.0, next_time - time.monotonic())):
            self._write_frame()
            next_time += period
            next_time = max(next_time, time.monotonic() - period)

    def _write_frame(self) -> None:
        with self._lock:
            if self._silent or self._master_fd is None:
                return
            frame = self._frame
            if self._rng.random() < self.corrupt_ratio:
                frame = self._corrupt(frame, self._rng)
                self.counters.frames_corrupted += 1
            try:
                written = os.write(self._master_fd, frame)
            except OSError:
                written = 0
            if written == len(frame):
                self.counters.frames_sent += 1
            else:
                self.counters.frames_dropped += 1


def _parse_arguments(
        argv: Sequence[str] | None) -> tuple[argparse.Namespace, argparse.ArgumentParser]:
    parser = argparse.ArgumentParser(
        prog="roadwatch_simulator",
        description="Simulate a RoadWatch pavement temperature sensor on a pseudo-terminal; "
                    "prints the device path, runs until SIGINT/SIGTERM (or --duration).")
    parser.add_argument("--link", help="create this symlink to the pty slave device")
    air = parser.add_mutually_exclusive_group()
    air.add_argument("--air-f", type=float, help="air temperature in °F")
    air.add_argument("--air-c", type=float, help="air temperature in °C")
    pavement = parser.add_mutually_exclusive_group()
    pavement.add_argument("--pavement-f", type=float, help="pavement temperature in °F")
    pavement.add_argument("--pavement-c", type=float, help="pavement temperature in °C")
    parser.add_argument("--rate", type=float, default=DEFAULT_RATE_HZ,
                        help=f"frames per second (default {DEFAULT_RATE_HZ})")
    parser.add_argument("--corrupt-ratio", type=float, default=0.0,
                        help="fraction of frames corrupted at random (default 0)")
    parser.add_argument("--duration", type=float, default=None,
                        help="stop after this many seconds (default: until a signal)")
    parser.add_argument("--seed", type=int, default=None, help="random seed for corruption")
    return parser.parse_args(argv), parser


def _celsius(value_f: float | None, value_c: float | None, default_f: float) -> float:
    if value_c is not None:
        return value_c
    return fahrenheit_to_celsius(default_f if value_f is None else value_f)


def main(argv: Sequence[str] | None = None) -> int:
    """CLI entry point: print the device path, send frames until SIGINT/SIGTERM; return 0."""
    arguments, parser = _parse_arguments(argv)
    try:
        simulator = RoadWatchSimulator(
            rate_hz=arguments.rate,
            air_temperature_c=_celsius(arguments.air_f, arguments.air_c,
                                       DEFAULT_AIR_TEMPERATURE_F),
            pavement_temperature_c=_celsius(arguments.pavement_f, arguments.pavement_c,
                                            DEFAULT_PAVEMENT_TEMPERATURE_F),
            corrupt_ratio=arguments.corrupt_ratio, link_path=arguments.link,
            seed=arguments.seed)
    except RoadWatchError as exc:
        parser.error(str(exc))
    stop_signals: list[int] = []

    def request_stop(signum: int, _frame: FrameType | None) -> None:
        stop_signals.append(signum)

    previous = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        with simulator:
            print(simulator.device_path, flush=True)
            deadline = math.inf if arguments.duration is None \
                else time.monotonic() + arguments.duration
            while not stop_signals and time.monotonic() < deadline:
                time.sleep(_STOP_POLL_S)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

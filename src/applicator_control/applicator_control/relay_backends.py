"""Digital outputs that drive the applicator relay (report §3.1).

A digital output drives a solid-state relay wired in parallel with the Force America "Burst"
switch. As wired in §3.1 the output is active low: the I/O pin is turned "off" (low) to sink
the relay's 5 V input current and turn the applicator on. ``on`` is always the logical
applicator state; ``active_low`` maps it to the electrical level (True = high).

Every backend drives the output to OFF when opened and again before it is closed.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable
import time
from typing import Any

from applicator_control.errors import RelayError, RelayUnavailable, UnknownNameError


class RelayBackend(ABC):
    """Logical on/off output with active-low mapping and OFF-on-open/close."""

    name = 'abstract'

    def __init__(self, active_low: bool = True) -> None:
        self._active_low = active_low
        self._level: bool | None = None

    @property
    def active_low(self) -> bool:
        return self._active_low

    @property
    def is_open(self) -> bool:
        return self._level is not None

    @property
    def level(self) -> bool | None:
        """Electrical level last driven (True = high); None while closed."""
        return self._level

    def level_for(self, on: bool) -> bool:
        """Electrical level that puts the applicator in logical state ``on``."""
        return on != self._active_low

    def open(self) -> None:
        """Claim the output and drive it to OFF; raises RelayUnavailable."""
        if self.is_open:
            return
        off = self.level_for(False)
        self._open_device(off)
        self._level = off

    def set(self, on: bool) -> None:
        """Drive the output to logical state ``on``."""
        if not self.is_open:
            raise RelayError(f'{self.name} relay output is not open')
        level = self.level_for(on)
        self._write(level)
        self._level = level

    def get(self) -> bool:
        """Logical state last driven."""
        if self._level is None:
            raise RelayError(f'{self.name} relay output is not open')
        return self._level != self._active_low

    def close(self) -> None:
        """Drive OFF, then release the output (released even if driving OFF fails)."""
        if not self.is_open:
            return
        try:
            self._write(self.level_for(False))
        finally:
            self._level = None
            self._close_device()

    @abstractmethod
    def _open_device(self, initial_level: bool) -> None:
        """Claim the output with ``initial_level`` as its first value."""

    @abstractmethod
    def _write(self, level: bool) -> None:
        """Drive the electrical level."""

    @abstractmethod
    def _close_device(self) -> None:
        """Release the output."""


class SimRelay(RelayBackend):
    """In-memory output that records the last driven levels as ``(time, level)``.

    The timeline keeps the newest ``history`` writes, so a long run stays in bounded memory.
    """

    name = 'sim'

    def __init__(
        self,
        active_low: bool = True,
        clock: Callable[[], float] = time.monotonic,
        history: int = 10_000,
    ) -> None:
        super().__init__(active_low)
        self._clock = clock
        self.timeline: deque[tuple[float, bool]] = deque(maxlen=history)

    def _open_device(self, initial_level: bool) -> None:
        self._write(initial_level)

    def _write(self, level: bool) -> None:
        self.timeline.append((self._clock(), level))

    def _close_device(self) -> None:
        """Nothing to release."""


class GpiodRelay(RelayBackend):
    """A GPIO line through the ``gpiod`` (libgpiod v2) Python bindings."""

    name = 'gpiod'

    def __init__(
        self,
        chip_path: str = '/dev/gpiochip0',
        line_offset: int = 0,
        consumer: str = 'applicator_control',
        active_low: bool = True,
    ) -> None:
        super().__init__(active_low)
        self._chip_path = chip_path
        self._offset = line_offset
        self._consumer = consumer
        self._request: Any = None
        self._values: Any = None

    def _open_device(self, initial_level: bool) -> None:
        try:
            import gpiod
            from gpiod.line import Direction, Value
        except ImportError as error:
            raise RelayUnavailable(
                f'python gpiod (libgpiod v2 bindings) is not installed: {error}'
            ) from error
        self._values = {True: Value.ACTIVE, False: Value.INACTIVE}
        settings = gpiod.LineSettings(
            direction=Direction.OUTPUT, output_value=self._values[initial_level]
        )
        try:
            self._request = gpiod.request_lines(
                self._chip_path, consumer=self._consumer, config={self._offset: settings}
            )
        except (OSError, ValueError) as error:
            raise RelayUnavailable(
                f'cannot request GPIO line {self._offset} on {self._chip_path}: {error}'
            ) from error

    def _write(self, level: bool) -> None:
        try:
            self._request.set_value(self._offset, self._values[level])
        except OSError as error:
            raise RelayError(f'writing GPIO line {self._offset}: {error}') from error

    def _close_device(self) -> None:
        request, self._request = self._request, None
        request.release()


class ComediRelay(RelayBackend):
    """A DIO channel of a comedi board (the PCI I/O board of §3.1) via ``daq_driver``.

    The default ``subdevice`` 2 is the DIO subdevice of NI E/M-series boards; check the
    board's layout with ``comedi_board_info``.
    """

    name = 'comedi'

    def __init__(
        self,
        device_path: str = '/dev/comedi0',
        subdevice: int = 2,
        channel: int = 0,
        active_low: bool = True,
    ) -> None:
        super().__init__(active_low)
        self._device_path = device_path
        self._subdevice = subdevice
        self._channel = channel
        self._device: Any = None

    def _open_device(self, initial_level: bool) -> None:
        try:
            from daq_driver.comedi_binding import ComediDevice, ComediUnavailable
        except ImportError as error:
            raise RelayUnavailable(
                f'daq_driver comedi binding is not available: {error}'
            ) from error
        try:
            device = ComediDevice(self._device_path)
        except (ComediUnavailable, OSError) as error:
            raise RelayUnavailable(
                f'cannot open comedi device {self._device_path}: {error}'
            ) from error
        try:
            device.dio_config(self._subdevice, self._channel, output=True)
            device.dio_write(self._subdevice, self._channel, int(initial_level))
        except Exception as error:
            device.close()
            raise RelayUnavailable(
                f'cannot configure comedi DIO {self._subdevice}/{self._channel} on '
                f'{self._device_path}: {error}'
            ) from error
        self._device = device

    def _write(self, level: bool) -> None:
        try:
            self._device.dio_write(self._subdevice, self._channel, int(level))
        except Exception as error:
            raise RelayError(
                f'writing comedi DIO {self._subdevice}/{self._channel}: {error}'
            ) from error

    def _close_device(self) -> None:
        device, self._device = self._device, None
        device.close()


RELAY_BACKENDS: dict[str, type[RelayBackend]] = {
    backend.name: backend for backend in (SimRelay, GpiodRelay, ComediRelay)
}


def make_relay(name: str, **params: Any) -> RelayBackend:
    """Construct the backend called ``name`` (sim, gpiod or comedi) with ``params``."""
    try:
        backend = RELAY_BACKENDS[name]
    except KeyError:
        valid = ', '.join(RELAY_BACKENDS)
        raise UnknownNameError(f'unknown relay backend {name!r}; valid names: {valid}') from None
    try:
        return backend(**params)
    except TypeError as error:
        raise UnknownNameError(f'bad parameters for relay backend {name!r}: {error}') from error

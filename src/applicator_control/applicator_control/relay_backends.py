"""Digital outputs that drive the applicator relay (report §3.1).

A digital output drives a solid-state relay wired in parallel with the Force America "Burst"
switch. As wired in §3.1 the output is active low: the I/O pin is turned "off" (low) to sink
the relay's 5 V input current and turn the applicator on. ``on`` is always the logical
applicator state; ``active_low`` maps it to the electrical level (True = high).

Every backend drives the output to OFF when opened and again before it is closed, reads
the output back, and may drive a second output, the heartbeat of an external watchdog
(see watchdog_hardware and the package README for the wiring).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable
import os
import time
from typing import Any

from applicator_control.errors import (
    ConfigurationError,
    RelayError,
    RelayUnavailable,
    UnknownNameError,
)
from applicator_control.watchdog_hardware import PinSample, format_pin_sample


class RelayBackend(ABC):
    """Logical on/off output with active-low mapping, read-back, OFF-on-open/close, and an
    optional heartbeat output for the external watchdog (see watchdog_hardware)."""

    name = 'abstract'

    def __init__(self, active_low: bool = True, heartbeat: bool = False) -> None:
        self._active_low = active_low
        self._has_heartbeat = heartbeat
        self._open = False
        self._heartbeat_level = False

    @property
    def active_low(self) -> bool:
        return self._active_low

    @property
    def has_heartbeat(self) -> bool:
        """Whether a heartbeat output is configured for an external watchdog."""
        return self._has_heartbeat

    @property
    def is_open(self) -> bool:
        return self._open

    def level_for(self, on: bool) -> bool:
        """Electrical level that puts the applicator in logical state ``on``."""
        return on != self._active_low

    def open(self) -> None:
        """Claim the outputs, the relay OFF and the heartbeat low; raises RelayUnavailable."""
        if self._open:
            return
        self._heartbeat_level = False
        self._open_device(self.level_for(False))
        self._open = True

    def set(self, on: bool) -> None:
        """Drive the relay output to logical state ``on``; raises RelayError."""
        self._require_open()
        self._write(self.level_for(on))

    def read(self) -> bool:
        """Electrical level of the relay output as read back (True = high); raises
        RelayError."""
        self._require_open()
        return self._read()

    def toggle_heartbeat(self) -> None:
        """Invert the heartbeat output; raises RelayError."""
        self._require_open()
        if not self._has_heartbeat:
            raise RelayError(f'{self.name} relay output has no heartbeat output')
        self._write_heartbeat(not self._heartbeat_level)
        self._heartbeat_level = not self._heartbeat_level

    def close(self) -> None:
        """Drive OFF, then release the outputs (released even if driving OFF fails)."""
        if not self._open:
            return
        try:
            self._write(self.level_for(False))
        finally:
            self._open = False
            self._close_device()

    def _require_open(self) -> None:
        if not self._open:
            raise RelayError(f'{self.name} relay output is not open')

    @abstractmethod
    def _open_device(self, initial_level: bool) -> None:
        """Claim the relay output with ``initial_level`` and the heartbeat (if any) low."""

    @abstractmethod
    def _write(self, level: bool) -> None:
        """Drive the relay output's electrical level."""

    @abstractmethod
    def _read(self) -> bool:
        """Read the relay output's electrical level back."""

    @abstractmethod
    def _write_heartbeat(self, level: bool) -> None:
        """Drive the heartbeat output's electrical level."""

    @abstractmethod
    def _close_device(self) -> None:
        """Release the outputs."""


class SimRelay(RelayBackend):
    """Simulated outputs. ``timeline`` keeps the newest ``history`` relay levels as
    ``(time, level)``; ``pin_log``, if given, is a file to which every write of either
    output appends ``time,relay,heartbeat`` (watchdog_hardware's format, CLOCK_MONOTONIC),
    so a process outside this one can model the watchdog hardware, even after this one
    was killed. Set ``fail_writes`` or ``fail_reads`` to inject output failures.
    """

    name = 'sim'

    def __init__(
        self,
        active_low: bool = True,
        heartbeat: bool = True,
        pin_log: str = '',
        clock: Callable[[], float] = time.monotonic,
        history: int = 10_000,
    ) -> None:
        super().__init__(active_low, heartbeat)
        self._clock = clock
        self._pin_log_path = pin_log
        self._pin_log: int | None = None
        self._pins = [self.level_for(False), False]
        self.timeline: deque[tuple[float, bool]] = deque(maxlen=history)
        self.fail_writes = False
        self.fail_reads = False

    def _open_device(self, initial_level: bool) -> None:
        if self._pin_log_path:
            try:
                self._pin_log = os.open(self._pin_log_path,
                                        os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            except OSError as error:
                raise RelayUnavailable(
                    f'cannot open the sim pin log {self._pin_log_path}: {error}') from error
        self._pins = [initial_level, False]
        self._record(relay=True)

    def _write(self, level: bool) -> None:
        self._fail_if(self.fail_writes, 'write')
        self._pins[0] = level
        self._record(relay=True)

    def _read(self) -> bool:
        self._fail_if(self.fail_reads, 'read')
        return self._pins[0]

    def _write_heartbeat(self, level: bool) -> None:
        self._fail_if(self.fail_writes, 'write')
        self._pins[1] = level
        self._record(relay=False)

    def _close_device(self) -> None:
        if self._pin_log is not None:
            os.close(self._pin_log)
            self._pin_log = None

    def _fail_if(self, failing: bool, what: str) -> None:
        if failing:
            raise RelayError(f'injected sim {what} failure')

    def _record(self, relay: bool) -> None:
        now = self._clock()
        if relay:
            self.timeline.append((now, self._pins[0]))
        if self._pin_log is not None:
            os.write(self._pin_log, format_pin_sample(PinSample(now, *self._pins)).encode())


class GpiodRelay(RelayBackend):
    """GPIO lines through the ``gpiod`` (libgpiod v2) Python bindings: the relay on
    ``line_offset``, the heartbeat on ``heartbeat_line_offset`` (-1: none)."""

    name = 'gpiod'

    def __init__(
        self,
        chip_path: str = '/dev/gpiochip0',
        line_offset: int = 0,
        heartbeat_line_offset: int = -1,
        consumer: str = 'applicator_control',
        active_low: bool = True,
    ) -> None:
        super().__init__(active_low, heartbeat=heartbeat_line_offset >= 0)
        if heartbeat_line_offset == line_offset:
            raise ConfigurationError(
                f'the heartbeat needs its own GPIO line, not the relay line {line_offset}')
        self._chip_path = chip_path
        self._offset = line_offset
        self._heartbeat_offset = heartbeat_line_offset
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
        config = {self._offset: gpiod.LineSettings(
            direction=Direction.OUTPUT, output_value=self._values[initial_level])}
        if self.has_heartbeat:
            config[self._heartbeat_offset] = gpiod.LineSettings(
                direction=Direction.OUTPUT, output_value=Value.INACTIVE)
        try:
            self._request = gpiod.request_lines(
                self._chip_path, consumer=self._consumer, config=config)
        except (OSError, ValueError) as error:
            raise RelayUnavailable(
                f'cannot request GPIO lines {list(config)} on {self._chip_path}: {error}'
            ) from error

    def _write(self, level: bool) -> None:
        self._set_line(self._offset, level)

    def _read(self) -> bool:
        try:
            return self._request.get_value(self._offset) == self._values[True]
        except OSError as error:
            raise RelayError(f'reading GPIO line {self._offset}: {error}') from error

    def _write_heartbeat(self, level: bool) -> None:
        self._set_line(self._heartbeat_offset, level)

    def _set_line(self, offset: int, level: bool) -> None:
        try:
            self._request.set_value(offset, self._values[level])
        except OSError as error:
            raise RelayError(f'writing GPIO line {offset}: {error}') from error

    def _close_device(self) -> None:
        request, self._request = self._request, None
        request.release()


class ComediRelay(RelayBackend):
    """DIO channels of a comedi board (the PCI I/O board of §3.1) via ``daq_driver``: the
    relay on ``channel``, the heartbeat on ``heartbeat_channel`` (-1: none).

    The default ``subdevice`` 2 is the DIO subdevice of NI E/M-series boards; check the
    board's layout with ``comedi_board_info``.
    """

    name = 'comedi'

    def __init__(
        self,
        device_path: str = '/dev/comedi0',
        subdevice: int = 2,
        channel: int = 0,
        heartbeat_channel: int = -1,
        active_low: bool = True,
    ) -> None:
        super().__init__(active_low, heartbeat=heartbeat_channel >= 0)
        if heartbeat_channel == channel:
            raise ConfigurationError(
                f'the heartbeat needs its own DIO channel, not the relay channel {channel}')
        self._device_path = device_path
        self._subdevice = subdevice
        self._channel = channel
        self._heartbeat_channel = heartbeat_channel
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
        outputs = [(self._channel, initial_level)]
        if self.has_heartbeat:
            outputs.append((self._heartbeat_channel, False))
        try:
            for channel, level in outputs:
                device.dio_config(self._subdevice, channel, output=True)
                device.dio_write(self._subdevice, channel, int(level))
        except Exception as error:
            device.close()
            raise RelayUnavailable(
                f'cannot configure comedi DIO {self._subdevice}/{channel} on '
                f'{self._device_path}: {error}'
            ) from error
        self._device = device

    def _write(self, level: bool) -> None:
        self._write_channel(self._channel, level)

    def _read(self) -> bool:
        try:
            return bool(self._device.dio_read(self._subdevice, self._channel))
        except Exception as error:
            raise RelayError(
                f'reading comedi DIO {self._subdevice}/{self._channel}: {error}'
            ) from error

    def _write_heartbeat(self, level: bool) -> None:
        self._write_channel(self._heartbeat_channel, level)

    def _write_channel(self, channel: int, level: bool) -> None:
        try:
            self._device.dio_write(self._subdevice, channel, int(level))
        except Exception as error:
            raise RelayError(
                f'writing comedi DIO {self._subdevice}/{channel}: {error}'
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

"""Fail-safe supervision of the applicator relay output (report §3.1).

An applicator stuck ON spreads material along the whole route, so an ON is a lease, never
a latch, and the output is driven OFF whenever the supervisor cannot trust its commands:

* lease: an ON holds until its ``valid_until`` (seconds on the node's ROS clock); a newer
  command renews or ends it. An ON without a lease (0) or whose lease has already expired
  when it arrives is refused and counted, and the output goes OFF;
* watchdog: no command for longer than ``watchdog_s`` of wall time (counted from
  :meth:`start` until the first command) → OFF, latched until a fresh command arrives;
* a stale command, older than ``watchdog_s`` by its stamp when it arrives (a reliable
  backlog delivered after the relay process or the link stalled), is counted and ignored:
  it neither switches the output nor feeds the watchdog;
* every write is read back; a failed write, read or a wrong read-back turns the target OFF
  and is retried on every tick until the output reads back OFF. A level that cannot be
  read is UNKNOWN, never OFF;
* heartbeat: each beat of :meth:`tick` toggles the external watchdog's heartbeat only if
  the output reads back as commanded, so the hardware also cuts a sick output;
* :meth:`shutdown` → OFF and the outputs are released.

Call :meth:`tick` every state period; the wall clock is injectable for tests.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
import time

from applicator_control.errors import ConfigurationError, RelayError
from applicator_control.relay_backends import RelayBackend

MAX_WATCHDOG_S = 2.0
"""s; the longest wall time an ON may outlive its last command."""
MAX_SIM_TIME_WATCHDOG_S = 10.0
"""s; the same on simulated time (a replay, never a truck): a replay paused by a busy
machine holds its /clock, and with it every command, for seconds of wall time."""
MIN_STATE_PERIOD_S = 0.01
"""s; a shorter state period would only load the machine."""
HARDWARE_TIMEOUT_RANGE_S = (0.05, 1.0)
"""s; what a retriggerable monostable (or a DAQ board's watchdog) is set to."""
BEATS_PER_HARDWARE_TIMEOUT = 2.0
"""The heartbeat toggles every state period: at least this many edges per hardware
timeout, so one late tick does not cut the output."""
TICKS_PER_WATCHDOG = 4.0
"""The watchdog and the lease are checked at least this many times per watchdog_s."""


class Output(IntEnum):
    """The output as read back (values of friction_msgs/ApplicatorState OUTPUT_*)."""

    OFF = 0
    ON = 1
    UNKNOWN = 2


class Heartbeat:
    """Values of ApplicatorState.hardware_watchdog."""

    ABSENT = 'absent'
    TOGGLING = 'toggling'
    STOPPED = 'stopped'


@dataclass(frozen=True)
class RelayLimits:
    """The bounded safety parameters; an invalid set raises ConfigurationError."""

    watchdog_s: float = 1.0
    state_period_s: float = 0.1
    hardware_timeout_s: float = 0.25
    simulated_time: bool = False
    """On simulated time watchdog_s may reach MAX_SIM_TIME_WATCHDOG_S."""

    def __post_init__(self) -> None:
        most = MAX_SIM_TIME_WATCHDOG_S if self.simulated_time else MAX_WATCHDOG_S
        if not 0.0 < self.watchdog_s <= most:
            clock = 'on simulated time' if self.simulated_time else 'on a real clock'
            raise ConfigurationError(
                f'watchdog_s must be in (0, {most}] s {clock}, not {self.watchdog_s}')
        low, high = HARDWARE_TIMEOUT_RANGE_S
        if not low <= self.hardware_timeout_s <= high:
            raise ConfigurationError(
                f'hardware_timeout_s must be in [{low}, {high}] s, '
                f'not {self.hardware_timeout_s}')
        longest = min(self.watchdog_s / TICKS_PER_WATCHDOG,
                      self.hardware_timeout_s / BEATS_PER_HARDWARE_TIMEOUT)
        if not MIN_STATE_PERIOD_S <= self.state_period_s <= longest:
            raise ConfigurationError(
                f'state_period_s must be in [{MIN_STATE_PERIOD_S}, {longest:g}] s '
                f'(at most watchdog_s / {TICKS_PER_WATCHDOG:g} and hardware_timeout_s / '
                f'{BEATS_PER_HARDWARE_TIMEOUT:g}), not {self.state_period_s}')


@dataclass(frozen=True)
class RelayState:
    """Snapshot of the output (fields follow friction_msgs/ApplicatorState)."""

    output: Output
    output_level: bool | None
    """Electrical level read back (True = high); None when unknown."""
    commanded_on: bool
    lease_expiry: float | None
    """ROS-clock s at which the current ON ends unless renewed; None when OFF."""
    last_command_age_s: float | None
    fault: str
    backend: str
    hardware_watchdog: str
    stale_commands: int = 0
    """Commands ignored so far because they arrived older than the watchdog."""
    refused_commands: int = 0
    """ONs refused so far: without a lease, or expired on arrival."""
    output_errors: int = 0
    """Failed writes, reads and wrong read-backs so far."""

    @property
    def applicator_on(self) -> bool:
        return self.output is Output.ON


class RelaySupervisor:
    """Applies leased on/off commands to a :class:`RelayBackend` with a watchdog."""

    def __init__(
        self,
        backend: RelayBackend,
        limits: RelayLimits | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._backend = backend
        self.limits = limits or RelayLimits()
        self._clock = clock
        self._running = False
        self._shut_down = False
        self._watch_from = 0.0
        self._last_command_at: float | None = None
        self._commanded = False
        self._target = False
        self._lease_until: float | None = None
        self._watchdog_tripped = False
        self._fault = ''
        self._output_error = ''
        self._heartbeat_error = ''
        self._level: bool | None = None
        self._heartbeat = Heartbeat.STOPPED if backend.has_heartbeat else Heartbeat.ABSENT
        self._stale_commands = 0
        self._refused_commands = 0
        self._output_errors = 0

    def start(self) -> RelayState:
        """Open the backend (output OFF); RelayUnavailable propagates."""
        if self._shut_down:
            raise RelayError('relay supervisor was shut down')
        self._backend.open()
        self._running = True
        self._watch_from = self._clock()
        self._check_output()
        return self.snapshot()

    def command(self, on: bool, ros_now: float, valid_until: float = 0.0,
                age_s: float = 0.0) -> RelayState:
        """Apply a command that is `age_s` old by its stamp, an ON leased until
        `valid_until` (ROS-clock s; 0: no lease). A fresh command clears a latched fault;
        a stale one (older than the watchdog) is counted and ignored."""
        self._require_running()
        if age_s > self.limits.watchdog_s:
            self._stale_commands += 1
            return self.snapshot()
        self._commanded = on
        self._last_command_at = self._watch_from = self._clock()
        self._watchdog_tripped = False
        self._fault = ''
        if on and valid_until <= 0.0:
            self._refuse('refused an ON without a lease (valid_until 0)')
        elif on and valid_until <= ros_now:
            self._refuse(f'refused an ON whose lease expired {ros_now - valid_until:.3f} s '
                         'before it arrived')
        else:
            self._target = on
            self._lease_until = valid_until if on else None
            self._drive()
        return self.snapshot()

    def tick(self, ros_now: float, beat: bool = False) -> RelayState:
        """Check the lease (at `ros_now`) and the watchdog, retry or verify the output, and
        with `beat` toggle the heartbeat if the output reads back as commanded."""
        self._require_running()
        age = self._clock() - self._watch_from
        if age > self.limits.watchdog_s and not self._watchdog_tripped:
            self._watchdog_tripped = True
            self._force_off(f'watchdog: no command for {age:.3f} s '
                            f'(limit {self.limits.watchdog_s:.3f} s)')
        elif self._target and self._lease_until is not None and ros_now >= self._lease_until:
            self._force_off(f'lease: the ON expired at {self._lease_until:.3f} s '
                            f'(now {ros_now:.3f} s)')
        elif self._output_error:
            self._drive()  # retried until it reads back as commanded
        else:
            self._check_output()
            if self._output_error and self._target:
                self._force_off(self._output_error)
            elif self._output_error:
                self._drive()
        if beat:
            self._beat()
        return self.snapshot()

    def shutdown(self) -> RelayState:
        """Drive OFF and release the outputs; idempotent."""
        if not self._shut_down:
            self._shut_down = True
            self._running = False
            self._target = False
            self._lease_until = None
            if self._backend.has_heartbeat:
                self._heartbeat = Heartbeat.STOPPED
            try:
                self._backend.close()
                self._level = self._backend.level_for(False)  # written before the release
            except Exception as error:  # the output state is unknown: say so
                self._level = None
                self._fault = f'shutdown: could not drive OFF: {error}'
        return self.snapshot()

    def snapshot(self) -> RelayState:
        if self._level is None:
            output = Output.UNKNOWN
        elif self._level == self._backend.level_for(True):
            output = Output.ON
        else:
            output = Output.OFF
        age = None if self._last_command_at is None else self._clock() - self._last_command_at
        return RelayState(
            output=output,
            output_level=self._level,
            commanded_on=self._commanded,
            lease_expiry=self._lease_until if self._target else None,
            last_command_age_s=age,
            fault='; '.join(part for part in (self._fault, self._output_error,
                                              self._heartbeat_error) if part),
            backend=self._backend.name,
            hardware_watchdog=self._heartbeat,
            stale_commands=self._stale_commands,
            refused_commands=self._refused_commands,
            output_errors=self._output_errors,
        )

    def _refuse(self, reason: str) -> None:
        self._refused_commands += 1
        self._force_off(reason)

    def _force_off(self, reason: str) -> None:
        self._fault = reason
        self._target = False
        self._lease_until = None
        self._drive()

    def _drive(self) -> None:
        """Drive the target and read it back; a failure while driving ON turns the target
        OFF at once (the fault is latched until a command succeeds)."""
        self._output_error = self._write_and_check(self._target)
        if self._output_error and self._target:
            self._fault = self._output_error
            self._target = False
            self._lease_until = None
            self._output_error = self._write_and_check(False)

    def _write_and_check(self, on: bool) -> str:
        """'' if the output reads back at `on`'s level after writing it, else why not. A
        failed OFF that reads back OFF is counted but is OFF; a failed ON never counts
        as ON."""
        try:
            self._backend.set(on)
            write_error = ''
        except Exception as error:  # any backend failure must end in OFF
            self._output_errors += 1
            write_error = f'relay error setting {"ON" if on else "OFF"}: {error}'
        problem = self._read_back(on)
        if problem or (write_error and on):
            return '; '.join(part for part in (write_error, problem) if part)
        return ''

    def _check_output(self) -> None:
        self._output_error = self._read_back(self._target)

    def _read_back(self, on: bool) -> str:
        """Read the level; '' if it is `on`'s, else why not (counted)."""
        try:
            self._level = self._backend.read()
        except Exception as error:
            self._level = None
            self._output_errors += 1
            return f'relay read-back failed: {error}'
        if self._level != self._backend.level_for(on):
            self._output_errors += 1
            return f'relay output reads back {"OFF" if on else "ON"} instead of ' \
                   f'{"ON" if on else "OFF"}'
        return ''

    def _beat(self) -> None:
        if not self._backend.has_heartbeat:
            return
        healthy = not self._output_error and self._level == self._backend.level_for(self._target)
        if not healthy:
            self._heartbeat = Heartbeat.STOPPED
            return
        try:
            self._backend.toggle_heartbeat()
            self._heartbeat = Heartbeat.TOGGLING
            self._heartbeat_error = ''
        except Exception as error:  # the hardware then cuts the output: say why
            self._heartbeat = Heartbeat.STOPPED
            self._output_errors += 1
            self._heartbeat_error = f'heartbeat stopped: {error}'

    def _require_running(self) -> None:
        if not self._running:
            raise RelayError('relay supervisor is not running (call start(), not after shutdown)')

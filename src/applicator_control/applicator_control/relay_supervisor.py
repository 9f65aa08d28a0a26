"""Fail-safe supervision of the applicator relay output (report §3.1).

An applicator stuck ON spreads material along the whole route, so the supervisor drives the
output OFF whenever it cannot trust its commands:

* watchdog: no command for longer than ``watchdog_s`` (counted from :meth:`start` until the
  first command) → OFF, and a fault is latched until a fresh command arrives;
* a stale command, older than ``watchdog_s`` by its stamp when it arrives (a reliable
  backlog delivered after the relay process or the link stalled), is counted and ignored:
  it neither switches the output nor feeds the watchdog;
* a backend exception while driving the output → one attempt to drive OFF, fault reported
  (and latched until a command succeeds);
* :meth:`shutdown` → OFF and the output is released.

Call :meth:`tick` periodically (well below ``watchdog_s``); the clock is injectable for tests.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import time

from applicator_control.errors import ConfigurationError, RelayError
from applicator_control.relay_backends import RelayBackend


@dataclass(frozen=True)
class RelayState:
    """Snapshot of the output (fields follow friction_msgs/ApplicatorState)."""

    output_level: bool | None
    applicator_on: bool
    commanded_on: bool
    last_command_age_s: float | None
    fault: str
    backend: str
    stale_commands: int = 0
    """Commands ignored so far because they arrived older than the watchdog."""


class RelaySupervisor:
    """Applies on/off commands to a :class:`RelayBackend` with a watchdog."""

    def __init__(
        self,
        backend: RelayBackend,
        watchdog_s: float = 1.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not watchdog_s > 0.0:
            raise ConfigurationError('watchdog_s must be > 0')
        self._backend = backend
        self._watchdog_s = watchdog_s
        self._clock = clock
        self._running = False
        self._watch_from = 0.0
        self._last_command_at: float | None = None
        self._commanded = False
        self._fault = ''
        self._watchdog_tripped = False
        self._level_known = True
        self._shut_down = False
        self._stale_commands = 0

    @property
    def watchdog_s(self) -> float:
        return self._watchdog_s

    def start(self) -> RelayState:
        """Open the backend (output OFF); RelayUnavailable propagates."""
        if self._shut_down:
            raise RelayError('relay supervisor was shut down')
        self._backend.open()
        self._running = True
        self._watch_from = self._clock()
        return self.snapshot()

    def command(self, on: bool, age_s: float = 0.0) -> RelayState:
        """Apply a command that is `age_s` old by its stamp; a fresh one clears a latched
        fault, a stale one (older than the watchdog) is counted and ignored."""
        self._require_running()
        if age_s > self._watchdog_s:
            self._stale_commands += 1
            return self.snapshot()
        self._commanded = on
        self._last_command_at = self._watch_from = self._clock()
        self._watchdog_tripped = False
        self._fault = ''
        self._drive(on)
        return self.snapshot()

    def tick(self) -> RelayState:
        """Check the watchdog."""
        self._require_running()
        age = self._clock() - self._watch_from
        if age > self._watchdog_s and not self._watchdog_tripped:
            self._watchdog_tripped = True
            self._fault = f'watchdog: no command for {age:.3f} s (limit {self._watchdog_s:.3f} s)'
            self._drive(False)
        return self.snapshot()

    def shutdown(self) -> RelayState:
        """Drive OFF and release the output; idempotent."""
        if not self._shut_down:
            self._shut_down = True
            self._running = False
            try:
                self._backend.close()
            except Exception as error:  # the output state is unknown: say so
                self._level_known = False
                self._fault = f'shutdown: could not drive OFF: {error}'
        return self.snapshot()

    def snapshot(self) -> RelayState:
        level = None
        if self._level_known:  # once released, the last level driven was OFF (close())
            backend = self._backend
            level = backend.level if backend.is_open else backend.level_for(False)
        age = None
        if self._last_command_at is not None:
            age = self._clock() - self._last_command_at
        return RelayState(
            output_level=level,
            applicator_on=level is not None and level == self._backend.level_for(True),
            commanded_on=self._commanded,
            last_command_age_s=age,
            fault=self._fault,
            backend=self._backend.name,
            stale_commands=self._stale_commands,
        )

    def _drive(self, on: bool) -> None:
        try:
            self._backend.set(on)
            self._level_known = True
            return
        except Exception as error:  # any backend failure must end in OFF
            fault = f'relay error setting {"ON" if on else "OFF"}: {error}'
        try:
            self._backend.set(False)
            self._level_known = True
        except Exception as error:
            self._level_known = False
            fault += f'; forcing OFF failed: {error}'
        self._fault = f'{self._fault}; {fault}' if self._fault else fault

    def _require_running(self) -> None:
        if not self._running:
            raise RelayError('relay supervisor is not running (call start(), not after shutdown)')

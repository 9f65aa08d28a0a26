"""Fail-safe relay supervisor: watchdog, backend failures, shutdown (injected clock)."""

import pytest

from applicator_control.errors import ConfigurationError, RelayError
from applicator_control.relay_backends import SimRelay
from applicator_control.relay_supervisor import RelaySupervisor


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


class FlakyRelay(SimRelay):
    """Fails to write the levels listed in ``failing``."""

    def __init__(self, clock, failing):
        super().__init__(clock=clock)
        self.failing = failing

    def _write(self, level):
        if level in self.failing:
            raise OSError(f'line stuck, cannot drive {level}')
        super()._write(level)


@pytest.fixture
def clock():
    return Clock()


def started(clock, relay=None, watchdog_s=1.0):
    relay = relay if relay is not None else SimRelay(clock=clock)
    supervisor = RelaySupervisor(relay, watchdog_s=watchdog_s, clock=clock)
    supervisor.start()
    return supervisor, relay


def test_start_is_off_and_commands_apply(clock):
    supervisor, relay = started(clock)
    state = supervisor.snapshot()
    assert (state.output_level, state.applicator_on, state.commanded_on) == (True, False, False)
    assert state.last_command_age_s is None and state.fault == '' and state.backend == 'sim'
    clock.now += 0.25
    state = supervisor.command(True)
    assert (state.output_level, state.applicator_on, state.commanded_on) == (False, True, True)
    clock.now += 0.5
    assert supervisor.snapshot().last_command_age_s == pytest.approx(0.5, abs=1e-12)
    assert list(relay.timeline) == [(100.0, True), (100.25, False)]


def test_watchdog_forces_off_and_latches_until_a_fresh_command(clock):
    supervisor, relay = started(clock)
    supervisor.command(True)
    clock.now += 1.0
    assert supervisor.tick().applicator_on  # exactly at the limit: still fine
    clock.now += 0.01
    state = supervisor.tick()
    assert not state.applicator_on and state.output_level is True
    assert state.commanded_on and state.fault.startswith('watchdog: no command for 1.010 s')
    clock.now += 5.0
    assert supervisor.tick().fault.startswith('watchdog')  # latched
    assert list(relay.timeline) == [(100.0, True), (100.0, False), (101.01, True)]
    state = supervisor.command(True)
    assert state.applicator_on and state.fault == ''


def test_watchdog_runs_from_start_before_any_command(clock):
    supervisor, relay = started(clock, watchdog_s=0.5)
    clock.now += 0.6
    state = supervisor.tick()
    assert state.fault.startswith('watchdog') and not state.applicator_on
    assert state.last_command_age_s is None
    assert list(relay.timeline) == [(100.0, True), (100.6, True)]


def test_backend_failure_forces_off_and_reports(clock):
    relay = FlakyRelay(clock, failing={False})  # the ON level (low) cannot be driven
    supervisor, _ = started(clock, relay)
    state = supervisor.command(True)
    assert not state.applicator_on and state.output_level is True
    assert 'relay error setting ON' in state.fault and 'line stuck' in state.fault
    relay.failing = set()
    assert supervisor.command(True).fault == ''


def test_failure_to_force_off_leaves_the_level_unknown(clock):
    relay = FlakyRelay(clock, failing=set())
    supervisor, _ = started(clock, relay)
    supervisor.command(True)
    relay.failing = {True, False}
    state = supervisor.command(False)
    assert state.output_level is None and not state.applicator_on
    assert 'forcing OFF failed' in state.fault


def test_shutdown_forces_off_and_is_final(clock):
    supervisor, relay = started(clock)
    supervisor.command(True)
    clock.now += 0.1
    state = supervisor.shutdown()
    assert state.output_level is True and not state.applicator_on  # released at OFF (high)
    assert relay.timeline[-1] == (100.1, True)
    assert supervisor.shutdown() == state
    with pytest.raises(RelayError):
        supervisor.command(True)
    with pytest.raises(RelayError):
        supervisor.start()


def test_shutdown_failure_is_reported(clock):
    relay = FlakyRelay(clock, failing=set())
    supervisor, _ = started(clock, relay)
    relay.failing = {True}
    state = supervisor.shutdown()
    assert 'shutdown' in state.fault and state.output_level is None


def test_not_started_and_bad_watchdog(clock):
    supervisor = RelaySupervisor(SimRelay(clock=clock), clock=clock)
    with pytest.raises(RelayError):
        supervisor.command(True)
    with pytest.raises(RelayError):
        supervisor.tick()
    with pytest.raises(ConfigurationError):
        RelaySupervisor(SimRelay(clock=clock), watchdog_s=0.0)


def test_a_stale_command_is_counted_and_ignored(clock):
    supervisor, relay = started(clock)
    state = supervisor.command(True, age_s=1.5)  # older than the 1 s watchdog
    assert not state.applicator_on and not state.commanded_on and state.stale_commands == 1
    assert state.last_command_age_s is None
    clock.now += 0.9
    state = supervisor.tick()  # the stale command did not feed the watchdog
    assert state.fault == ''
    clock.now += 0.2
    assert supervisor.tick().fault.startswith('watchdog')
    state = supervisor.command(True, age_s=1.0)  # at the limit: still fresh
    assert state.applicator_on and state.fault == '' and state.stale_commands == 1
    state = supervisor.command(False, age_s=2.0)  # a stale OFF is ignored as well ...
    assert state.applicator_on and state.stale_commands == 2
    clock.now += 1.01
    assert not supervisor.tick().applicator_on  # ... and the watchdog still ends the ON
    # output levels, active low: OFF at start, OFF on the trip, ON, OFF on the trip
    assert [level for _, level in relay.timeline] == [True, True, False, True]

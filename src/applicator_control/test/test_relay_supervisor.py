"""Fail-safe relay supervisor: lease, watchdog, read-back, heartbeat, shutdown (injected
clocks: `clock` is the wall clock, `ros` the node's ROS clock passed to each call)."""

import pytest

from applicator_control.errors import ConfigurationError, RelayError
from applicator_control.relay_backends import SimRelay
from applicator_control.relay_supervisor import (
    Heartbeat,
    Output,
    RelayLimits,
    RelaySupervisor,
)

ROS = 5000.0
"""ROS-clock s at the start of each test (the wall clock starts at 100 s)."""


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock():
    return Clock()


def started(clock, watchdog_s=1.0, heartbeat=True):
    relay = SimRelay(clock=clock, heartbeat=heartbeat)
    supervisor = RelaySupervisor(relay, RelayLimits(watchdog_s=watchdog_s), clock=clock)
    supervisor.start()
    return supervisor, relay


def levels(relay):
    return [level for _, level in relay.timeline]


def test_start_is_off_and_a_leased_on_applies(clock):
    supervisor, relay = started(clock)
    state = supervisor.snapshot()
    assert (state.output, state.output_level, state.commanded_on) == (Output.OFF, True, False)
    assert state.last_command_age_s is None and state.fault == '' and state.backend == 'sim'
    assert state.lease_expiry is None and state.hardware_watchdog == Heartbeat.STOPPED
    clock.now += 0.25
    state = supervisor.command(True, ROS, valid_until=ROS + 0.5)
    assert (state.output, state.output_level, state.commanded_on) == (Output.ON, False, True)
    assert state.applicator_on and state.lease_expiry == ROS + 0.5
    clock.now += 0.5
    assert supervisor.snapshot().last_command_age_s == pytest.approx(0.5, abs=1e-12)
    assert list(relay.timeline) == [(100.0, True), (100.25, False)]


def test_an_on_is_a_lease_that_ends_at_valid_until_unless_renewed(clock):
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    assert supervisor.tick(ROS + 0.4).applicator_on
    state = supervisor.command(True, ROS + 0.4, valid_until=ROS + 0.9)  # renewed
    assert state.lease_expiry == ROS + 0.9
    assert supervisor.tick(ROS + 0.8).applicator_on  # past the first lease: still ON
    state = supervisor.tick(ROS + 0.9)
    assert state.output is Output.OFF and state.lease_expiry is None
    assert state.fault.startswith('lease: the ON expired at 5000.900 s')
    assert state.commanded_on  # what the last command asked for
    assert levels(relay) == [True, False, False, True]  # OFF, ON, renewed ON, OFF
    state = supervisor.command(True, ROS + 1.0, valid_until=ROS + 1.5)
    assert state.applicator_on and state.fault == ''


def test_an_off_command_ends_the_lease(clock):
    supervisor, _ = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    state = supervisor.command(False, ROS + 0.1)
    assert state.output is Output.OFF and state.lease_expiry is None and state.fault == ''


@pytest.mark.parametrize(('valid_until', 'reason'), [
    (0.0, 'refused an ON without a lease (valid_until 0)'),
    (ROS - 0.25, 'refused an ON whose lease expired 0.250 s before it arrived'),
    (ROS, 'refused an ON whose lease expired 0.000 s before it arrived'),
])
def test_an_on_without_a_valid_lease_is_refused_and_counted(clock, valid_until, reason):
    supervisor, relay = started(clock)
    state = supervisor.command(True, ROS, valid_until=valid_until)
    assert state.output is Output.OFF and state.fault == reason
    assert state.refused_commands == 1 and state.lease_expiry is None
    assert levels(relay) == [True, True]  # OFF at start and again: never ON (low)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    state = supervisor.command(True, ROS + 0.1, valid_until=valid_until)  # ends a good ON
    assert state.output is Output.OFF and state.refused_commands == 2
    assert levels(relay) == [True, True, False, True]


def test_the_watchdog_ends_an_on_whose_lease_is_still_running(clock):
    """A stopped ROS clock (use_sim_time) never ends a lease: the wall-time watchdog does."""
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 10.0)
    clock.now += 1.0
    assert supervisor.tick(ROS).applicator_on  # exactly at the limit: still fine
    clock.now += 0.01
    state = supervisor.tick(ROS)
    assert state.output is Output.OFF and state.output_level is True
    assert state.commanded_on and state.fault.startswith('watchdog: no command for 1.010 s')
    clock.now += 5.0
    assert supervisor.tick(ROS).fault.startswith('watchdog')  # latched
    assert list(relay.timeline) == [(100.0, True), (100.0, False), (101.01, True)]
    state = supervisor.command(True, ROS, valid_until=ROS + 0.5)
    assert state.applicator_on and state.fault == ''


def test_watchdog_runs_from_start_before_any_command(clock):
    supervisor, relay = started(clock, watchdog_s=0.5)
    clock.now += 0.6
    state = supervisor.tick(ROS)
    assert state.fault.startswith('watchdog') and not state.applicator_on
    assert state.last_command_age_s is None
    assert list(relay.timeline) == [(100.0, True), (100.6, True)]


def test_a_stale_command_is_counted_and_ignored(clock):
    supervisor, relay = started(clock)
    lease = ROS + 5.0
    state = supervisor.command(True, ROS, lease, age_s=1.5)  # older than the 1 s watchdog
    assert not state.applicator_on and not state.commanded_on and state.stale_commands == 1
    assert state.last_command_age_s is None
    clock.now += 0.9
    state = supervisor.tick(ROS)  # the stale command did not feed the watchdog
    assert state.fault == ''
    clock.now += 0.2
    assert supervisor.tick(ROS).fault.startswith('watchdog')
    state = supervisor.command(True, ROS, lease, age_s=1.0)  # at the limit: still fresh
    assert state.applicator_on and state.fault == '' and state.stale_commands == 1
    state = supervisor.command(False, ROS, age_s=2.0)  # a stale OFF is ignored as well ...
    assert state.applicator_on and state.stale_commands == 2
    clock.now += 1.01
    assert not supervisor.tick(ROS).applicator_on  # ... and the watchdog still ends the ON
    # output levels, active low: OFF at start, OFF on the trip, ON, OFF on the trip
    assert levels(relay) == [True, True, False, True]


def test_a_failed_on_write_forces_off(clock):
    supervisor, relay = started(clock)
    relay.fail_writes = True
    state = supervisor.command(True, ROS, valid_until=ROS + 0.5)
    assert state.output is Output.OFF and state.output_level is True  # the pin never moved
    assert 'relay error setting ON: injected sim write failure' in state.fault
    assert state.lease_expiry is None
    assert state.output_errors == 3  # the ON write, its read-back, the OFF write
    relay.fail_writes = False
    assert supervisor.command(True, ROS, valid_until=ROS + 0.5).fault == ''


def test_a_failed_off_write_is_retried_every_tick_until_it_reads_back_off(clock):
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    relay.fail_writes = True
    state = supervisor.command(False, ROS + 0.1)
    assert state.output is Output.ON and state.output_level is False  # still ON: say so
    assert state.fault.startswith('relay error setting OFF')
    assert supervisor.tick(ROS + 0.2, beat=True).hardware_watchdog == Heartbeat.STOPPED
    assert supervisor.tick(ROS + 0.3).output is Output.ON  # retried, still failing
    relay.fail_writes = False
    state = supervisor.tick(ROS + 0.4, beat=True)
    assert state.output is Output.OFF and state.fault == ''
    assert state.hardware_watchdog == Heartbeat.TOGGLING
    assert levels(relay) == [True, False, True]


def test_an_unreadable_output_is_unknown_never_off(clock):
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    relay.fail_reads = True
    state = supervisor.command(False, ROS + 0.1)
    assert state.output is Output.UNKNOWN and state.output_level is None
    assert not state.applicator_on
    assert 'relay read-back failed: injected sim read failure' in state.fault
    writes = len(relay.timeline)
    state = supervisor.tick(ROS + 0.2, beat=True)
    assert state.output is Output.UNKNOWN and len(relay.timeline) == writes + 1  # retried
    assert state.hardware_watchdog == Heartbeat.STOPPED
    relay.fail_reads = False
    state = supervisor.tick(ROS + 0.3)
    assert state.output is Output.OFF and state.fault == ''


def test_a_wrong_read_back_while_on_forces_off(clock):
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    relay._pins[0] = True  # the line went high behind the backend's back
    state = supervisor.tick(ROS + 0.1)
    assert state.output is Output.OFF
    assert state.fault.startswith('relay output reads back OFF instead of ON')


def test_the_heartbeat_toggles_once_per_beat_only_while_the_output_is_as_commanded(clock):
    log = []
    relay = SimRelay(clock=clock)
    relay._write_heartbeat = log.append
    supervisor = RelaySupervisor(relay, clock=clock)
    supervisor.start()
    supervisor.tick(ROS)
    assert log == []  # only the beat of the steady timer toggles it
    for _ in range(3):
        assert supervisor.tick(ROS, beat=True).hardware_watchdog == Heartbeat.TOGGLING
    assert log == [True, False, True]
    relay.fail_reads = True
    assert supervisor.tick(ROS, beat=True).hardware_watchdog == Heartbeat.STOPPED
    assert log == [True, False, True]


def test_a_failed_heartbeat_write_is_reported(clock):
    supervisor, relay = started(clock)

    def fail(level):
        raise RelayError('line busy')

    relay._write_heartbeat = fail
    state = supervisor.tick(ROS, beat=True)
    assert state.hardware_watchdog == Heartbeat.STOPPED
    assert state.fault == 'heartbeat stopped: line busy' and state.output is Output.OFF


def test_without_a_heartbeat_output_the_watchdog_is_absent(clock):
    supervisor, _ = started(clock, heartbeat=False)
    assert supervisor.tick(ROS, beat=True).hardware_watchdog == Heartbeat.ABSENT


def test_shutdown_forces_off_and_is_final(clock):
    supervisor, relay = started(clock)
    supervisor.command(True, ROS, valid_until=ROS + 0.5)
    supervisor.tick(ROS, beat=True)
    clock.now += 0.1
    state = supervisor.shutdown()
    assert state.output is Output.OFF and state.output_level is True  # released at OFF
    assert state.hardware_watchdog == Heartbeat.STOPPED and state.lease_expiry is None
    assert relay.timeline[-1] == (100.1, True)
    assert supervisor.shutdown() == state
    with pytest.raises(RelayError):
        supervisor.command(True, ROS, ROS + 0.5)
    with pytest.raises(RelayError):
        supervisor.start()


def test_a_shutdown_failure_leaves_the_output_unknown(clock):
    supervisor, relay = started(clock)
    relay.fail_writes = True
    state = supervisor.shutdown()
    assert 'shutdown' in state.fault and state.output is Output.UNKNOWN


def test_not_started(clock):
    supervisor = RelaySupervisor(SimRelay(clock=clock), clock=clock)
    with pytest.raises(RelayError):
        supervisor.command(True, ROS, ROS + 0.5)
    with pytest.raises(RelayError):
        supervisor.tick(ROS)


@pytest.mark.parametrize(('limits', 'message'), [
    ({'watchdog_s': 0.0}, r'watchdog_s must be in \(0, 2.0\] s on a real clock, not 0.0'),
    ({'watchdog_s': 2.5}, 'watchdog_s must be in'),
    ({'watchdog_s': 0.2}, r'state_period_s must be in \[0.01, 0.05\] s'),
    ({'state_period_s': 0.005}, 'state_period_s must be in'),
    ({'hardware_timeout_s': 0.15}, r'state_period_s must be in \[0.01, 0.075\] s'),
    ({'hardware_timeout_s': 0.02}, r'hardware_timeout_s must be in \[0.05, 1.0\] s'),
    ({'hardware_timeout_s': 1.5}, 'hardware_timeout_s must be in'),
])
def test_the_safety_limits_are_bounded(limits, message):
    with pytest.raises(ConfigurationError, match=message):
        RelayLimits(**limits)


def test_the_limits_at_their_bounds():
    assert RelayLimits(watchdog_s=2.0, state_period_s=0.5, hardware_timeout_s=1.0)
    assert RelayLimits(watchdog_s=0.04, state_period_s=0.01, hardware_timeout_s=0.05)


def test_only_simulated_time_allows_a_watchdog_beyond_two_seconds():
    """A replay's paused /clock holds every command for seconds of wall time; a truck's
    relay never runs on simulated time, so there the bound stays 2 s."""
    with pytest.raises(ConfigurationError, match='on a real clock'):
        RelayLimits(watchdog_s=5.0)
    assert RelayLimits(watchdog_s=10.0, simulated_time=True).watchdog_s == 10.0
    with pytest.raises(ConfigurationError, match='on simulated time'):
        RelayLimits(watchdog_s=10.5, simulated_time=True)

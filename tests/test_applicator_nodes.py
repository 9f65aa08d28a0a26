"""The controller and relay nodes over DDS: commands, active-low output and fail-safe OFF."""

from __future__ import annotations

import signal
import time

from diagnostic_msgs.msg import DiagnosticArray
from graph_runner import latest_values
import pytest
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Temperature
from std_msgs.msg import Header

from applicator_control.qos import COMMAND_QOS, DECISION_QOS, ESTIMATE_QOS, STATE_QOS
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    WheelSamples,
)

from node_processes import finish, interrupt, start
from topic_probe import TopicProbe

WATCHDOG_S = 1.0
STATE_PERIOD_S = 0.1


@pytest.fixture
def probe():
    with TopicProbe('applicator_probe') as p:
        p.record('/applicator/state', ApplicatorState, STATE_QOS)
        p.record('/applicator/command', ApplicationCommand, COMMAND_QOS)
        yield p


def relay(*args: str):
    return start('applicator_control', 'relay_node', '--ros-args',
                 '-p', f'watchdog_s:={WATCHDOG_S}', '-p', f'state_period_s:={STATE_PERIOD_S}',
                 *args)


def latest_state(probe: TopicProbe) -> ApplicatorState | None:
    states = probe.messages('/applicator/state')
    return states[-1] if states else None


def test_relay_follows_commands_active_low_and_trips_its_watchdog(probe):
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        first = probe.messages('/applicator/state')[0]
        assert not first.applicator_on and first.relay_output, 'must start OFF (pin high)'
        commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
        assert probe.wait_for(lambda: commands.get_subscription_count() > 0, 10)
        for _ in range(10):
            commands.publish(ApplicationCommand(apply=True))
            time.sleep(0.05)
        state = latest_state(probe)
        assert state.applicator_on and state.commanded_on and not state.relay_output
        assert state.fault == ''
        stopped = time.monotonic()
        assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 5)
        tripped_after = time.monotonic() - stopped
        assert tripped_after <= WATCHDOG_S + 2 * STATE_PERIOD_S + 0.1, tripped_after
        assert latest_state(probe).fault.startswith('watchdog')
        assert latest_state(probe).relay_output  # OFF is the high level
    finally:
        code, output = interrupt(proc)
    assert code == 0, output


def test_relay_ignores_a_stale_command_and_counts_it(probe):
    probe.record('/diagnostics', DiagnosticArray, 50)
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
        # one command only: wait for the relay, not just this probe's own recorder
        assert probe.wait_for(lambda: commands.get_subscription_count() >= 2, 10)
        commands.publish(stamped(probe, True, age_s=5.0))
        assert probe.wait_for(lambda: stale_commands(probe) == '1', 5), \
            'stale command not counted'
        assert not latest_state(probe).applicator_on
        commands.publish(stamped(probe, True))
        assert probe.wait_for(lambda: latest_state(probe).applicator_on, 5), 'fresh ON ignored'
    finally:
        code, output = interrupt(proc)
    assert code == 0, output
    assert 'ignored a stale ON command, 5.0' in output, output


@pytest.fixture
def every_state():
    """A probe that keeps every relay state (the latched STATE_QOS keeps only the last)."""
    with TopicProbe('backlog_probe') as p:
        p.record('/applicator/state', ApplicatorState,
                 QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        yield p


def test_a_backlog_after_a_stall_does_not_switch_the_relay_on(every_state):
    """Stopped (SIGSTOP) while ON, the relay misses the switch to OFF; on SIGCONT its
    reader delivers the last 10 commands, the oldest still ON: the output must not follow
    them back ON."""
    probe = every_state
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
        assert probe.wait_for(lambda: commands.get_subscription_count() >= 1, 10)

        def send(apply: bool, seconds: float) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                commands.publish(stamped(probe, apply))
                time.sleep(0.2)  # the controller's heartbeat

        send(True, 1.0)
        assert probe.wait_for(lambda: latest_state(probe).applicator_on, 5), 'not ON'
        proc.send_signal(signal.SIGSTOP)
        send(True, 0.6)   # 3 ON commands the stopped relay does not take ...
        send(False, 1.4)  # ... then 7 OFF: its reader keeps the last 10 (COMMAND_QOS)
        resumed = len(probe.messages('/applicator/state'))
        proc.send_signal(signal.SIGCONT)
        send(False, 1.0)
        after = probe.messages('/applicator/state')[resumed:]
        assert after and not after[-1].applicator_on
        assert not any(state.applicator_on for state in after), \
            'the relay switched ON again from stale commands after the stall'
    finally:
        proc.send_signal(signal.SIGCONT)
        code, output = interrupt(proc)
    assert code == 0, output
    assert 'ignored a stale ON command' in output, output


def stamped(probe: TopicProbe, apply: bool, age_s: float = 0.0) -> ApplicationCommand:
    """A command stamped `age_s` before now on the probe's clock."""
    command = ApplicationCommand(apply=apply)
    command.header.stamp = (probe.node.get_clock().now() - Duration(seconds=age_s)).to_msg()
    return command


def stale_commands(probe: TopicProbe) -> str | None:
    """`stale_commands` of the relay's newest status on /diagnostics."""
    return latest_values(probe.messages('/diagnostics'), 'relay_node:').get('stale_commands')


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_relay_ends_off_on_signal(probe, stop_signal):
    proc = relay('-p', 'watchdog_s:=30.0')
    try:
        commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
        assert probe.wait_for(lambda: commands.get_subscription_count() > 0, 20)
        def commanded_on() -> bool:  # repeat like the controller's heartbeat: discovery
            commands.publish(ApplicationCommand(apply=True))  # may drop the very first
            return (s := latest_state(probe)) is not None and s.applicator_on
        assert probe.wait_for(commanded_on, 5)
        proc.send_signal(stop_signal)
        code, out = finish(proc)
    finally:
        if proc.poll() is None:
            interrupt(proc)
    assert code == 0, out
    assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 2), out
    assert latest_state(probe).relay_output


@pytest.mark.parametrize(('backend', 'expected'), [
    ('gpiod', 'gpiod'), ('comedi', 'comedi'), ('solenoid', "unknown relay backend 'solenoid'"),
])
def test_relay_reports_an_absent_backend_clearly(backend, expected):
    proc = relay('-p', f'backend:={backend}')
    code, out = finish(proc, timeout=30)
    assert code == 1, out
    assert expected in out and 'Traceback' not in out, out


def feed_cold_icy_road(probe: TopicProbe, seconds: float) -> None:
    """Publish what the sensors would say on ice at 10 °F and 30 mph for `seconds`."""
    estimates = probe.publisher('/friction/estimate', FrictionEstimate, ESTIMATE_QOS)
    decisions = probe.publisher('/friction/decision', FrictionDecision, DECISION_QOS)
    temps = probe.publisher('/roadwatch/pavement_temperature', Temperature,
                            qos_profile_sensor_data)
    samples = probe.publisher('/friction_wheel/samples', WheelSamples,
                              qos_profile_sensor_data)
    assert probe.wait_for(lambda: all(p.get_subscription_count() > 0
                                      for p in (estimates, decisions, temps, samples)), 20)
    clock = probe.node.get_clock()
    crossed = clock.now().to_msg()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        now = clock.now().to_msg()
        decisions.publish(FrictionDecision(header=Header(stamp=now), change_stamp=crossed,
                                           decision=FrictionDecision.DECISION_LOW))
        estimate = FrictionEstimate(mu=[0.15] * 20, valid=[True] * 20, sample_rate=400.0)
        estimate.header.stamp = now
        estimates.publish(estimate)
        temp = Temperature(temperature=-12.2)  # 10 °F
        temp.header.stamp = now
        temps.publish(temp)
        batch = WheelSamples(sample_rate=400.0, speed=[13.4] * 20)
        batch.header.stamp = now
        samples.publish(batch)
        time.sleep(0.05)


def test_killing_the_controller_turns_the_relay_off_within_the_watchdog(probe):
    relay_proc = relay()
    controller = start('applicator_control', 'controller_node')
    try:
        feed_cold_icy_road(probe, seconds=2.0)
        assert latest_state(probe) is not None and latest_state(probe).applicator_on, \
            'the controller should have switched the applicator on over ice at 10 °F'
        applied = [c for c in probe.messages('/applicator/command') if c.apply]
        assert applied[0].material == 'winter_sand' and applied[0].rate_lb_per_lane_mile > 0
        controller.send_signal(signal.SIGKILL)
        killed = time.monotonic()
        assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 5)
        off_after = time.monotonic() - killed
        assert off_after <= WATCHDOG_S + 2 * STATE_PERIOD_S + 0.1, off_after
        assert latest_state(probe).fault.startswith('watchdog')
    finally:
        controller.kill()
        finish(controller)
        code, output = interrupt(relay_proc)
    assert code == 0, output

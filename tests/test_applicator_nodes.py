"""The controller and relay nodes over DDS: leased commands, active-low output, fail-safe
OFF, the external watchdog's heartbeat and the relay's rates."""

from __future__ import annotations

from pathlib import Path
import signal
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_runner import latest_status, latest_values
import pytest
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Temperature
from std_msgs.msg import Header

from applicator_control.qos import COMMAND_QOS, DECISION_QOS, ESTIMATE_QOS, STATE_QOS
from applicator_control.relay_node import RelayNode
from applicator_control.watchdog_hardware import (
    heartbeat_edges,
    parse_pin_log,
    spreading_intervals,
)
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    WheelSamples,
)

from node_processes import finish, interrupt, start, wait_until
from topic_probe import TopicProbe

WATCHDOG_S = 1.0
STATE_PERIOD_S = 0.1
HARDWARE_TIMEOUT_S = 0.25
LEASE_S = 0.5
"""s; the lease the tests give an ON (the controller's depends on its inputs' freshness)."""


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


def stamped(probe: TopicProbe, apply: bool, age_s: float = 0.0,
            lease_s: float | None = LEASE_S) -> ApplicationCommand:
    """A command stamped `age_s` before now on the probe's clock; an ON leased for
    `lease_s` from its stamp (None: no lease)."""
    command = ApplicationCommand(apply=apply)
    stamp = probe.node.get_clock().now() - Duration(seconds=age_s)
    command.header.stamp = stamp.to_msg()
    if apply and lease_s is not None:
        command.valid_until = (stamp + Duration(seconds=lease_s)).to_msg()
    return command


def relay_values(probe: TopicProbe) -> dict[str, str]:
    """Key/values of the relay's newest status on /diagnostics."""
    return latest_values(probe.messages('/diagnostics'), 'relay_node:')


def command_publisher(probe: TopicProbe, readers: int = 1):
    commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
    assert probe.wait_for(lambda: commands.get_subscription_count() >= readers, 20)
    return commands


def keep_on(probe: TopicProbe, commands, **lease) -> bool:
    """Send a leased ON (repeated like the controller's heartbeat: discovery may drop the
    very first); true once the relay reports ON."""
    commands.publish(stamped(probe, True, **lease))
    return (state := latest_state(probe)) is not None and state.applicator_on


def test_relay_follows_commands_active_low_and_trips_its_watchdog(probe):
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        first = probe.messages('/applicator/state')[0]
        assert not first.applicator_on and first.relay_output, 'must start OFF (pin high)'
        assert first.output == ApplicatorState.OUTPUT_OFF
        commands = command_publisher(probe)
        for _ in range(10):  # leases far longer than the watchdog: the watchdog ends it
            commands.publish(stamped(probe, True, lease_s=30.0))
            time.sleep(0.05)
        state = latest_state(probe)
        assert state.applicator_on and state.commanded_on and not state.relay_output
        assert state.output == ApplicatorState.OUTPUT_ON and state.fault == ''
        assert Time.from_msg(state.lease_expiry).nanoseconds > 0
        stopped = time.monotonic()
        assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 5)
        tripped_after = time.monotonic() - stopped
        assert tripped_after <= WATCHDOG_S + 2 * STATE_PERIOD_S + 0.1, tripped_after
        state = latest_state(probe)
        assert state.fault.startswith('watchdog') and state.output == ApplicatorState.OUTPUT_OFF
        assert state.relay_output and Time.from_msg(state.lease_expiry).nanoseconds == 0
    finally:
        code, output = interrupt(proc)
    assert code == 0, output


def test_a_leased_on_ends_at_its_valid_until(probe):
    """One ON leased for 0.5 s, a watchdog of 2 s: the lease ends it, every state period."""
    proc = relay('-p', 'watchdog_s:=2.0')
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        commands = command_publisher(probe, readers=2)  # this probe's recorder and the relay
        on = stamped(probe, True)
        commands.publish(on)
        assert probe.wait_for(lambda: latest_state(probe).applicator_on, 5), 'not ON'
        published = Time.from_msg(latest_state(probe).lease_expiry)
        assert abs((published - Time.from_msg(on.valid_until)).nanoseconds) < 1000
        assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 5)
        off = Time.from_msg(latest_state(probe).header.stamp)
        late = (off - Time.from_msg(on.valid_until)).nanoseconds * 1e-9
        assert 0.0 <= late <= STATE_PERIOD_S + 0.1, late
        assert latest_state(probe).fault.startswith('lease: the ON expired')
    finally:
        code, output = interrupt(proc)
    assert code == 0, output


def test_relay_refuses_an_on_without_a_lease_and_ignores_a_stale_command(probe):
    probe.record('/diagnostics', DiagnosticArray, 50)
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        # one command at a time: wait for the relay, not just this probe's own recorder
        commands = command_publisher(probe, readers=2)
        commands.publish(stamped(probe, True, lease_s=None))  # as `ros2 topic pub` would
        commands.publish(stamped(probe, True, lease_s=-0.1))  # expired on arrival
        assert probe.wait_for(lambda: relay_values(probe).get('refused_commands') == '2', 5), \
            'ONs without a valid lease not counted'
        commands.publish(stamped(probe, True, age_s=5.0, lease_s=10.0))
        assert probe.wait_for(lambda: relay_values(probe).get('stale_commands') == '1', 5), \
            'stale command not counted'
        assert not any(state.applicator_on for state in probe.messages('/applicator/state'))
        commands.publish(stamped(probe, True))
        assert probe.wait_for(lambda: latest_state(probe).applicator_on, 5), 'fresh ON ignored'
    finally:
        code, output = interrupt(proc)
    assert code == 0, output
    assert 'refused an ON without a lease (valid_until 0)' in output, output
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
        commands = command_publisher(probe)

        def send(apply: bool, seconds: float) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                commands.publish(stamped(probe, apply, lease_s=2.0))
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


def test_the_relay_publishes_at_its_documented_rates(every_state):
    """Commands at 20 Hz for 3 s: the state every state period and on a change (not per
    command), /diagnostics once per diagnostics_period_s (1 s)."""
    probe = every_state
    probe.record('/diagnostics', DiagnosticArray, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    proc = relay()
    try:
        assert probe.wait_for(lambda: latest_state(probe) is not None, 20), 'no state'
        commands = command_publisher(probe)
        assert probe.wait_for(lambda: keep_on(probe, commands), 5), 'not ON'
        begin = time.monotonic()
        while time.monotonic() < begin + 3.0:
            commands.publish(stamped(probe, True))
            time.sleep(0.05)
        end = time.monotonic()
        states = [t for t, _ in probe.timed_messages('/applicator/state') if begin <= t < end]
        reports = [t for t, array in probe.timed_messages('/diagnostics') if begin <= t < end
                   and any(s.name.startswith('relay_node:') for s in array.status)]
    finally:
        code, output = interrupt(proc)
    assert code == 0, output
    assert 20 <= len(states) <= 3.0 / STATE_PERIOD_S + 5, len(states)
    assert 2 <= len(reports) <= 4, len(reports)


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_relay_ends_off_on_signal(probe, stop_signal):
    proc = relay('-p', 'watchdog_s:=2.0')
    try:
        commands = command_publisher(probe)
        assert probe.wait_for(lambda: keep_on(probe, commands, lease_s=30.0), 5)
        proc.send_signal(stop_signal)
        code, out = finish(proc)
    finally:
        if proc.poll() is None:
            interrupt(proc)
    assert code == 0, out
    assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 2), out
    assert latest_state(probe).relay_output


# --- the external watchdog: a heartbeat output, modelled from the sim pin log ----------


def process_stopped(proc) -> bool:
    """Whether the process is stopped (SIGSTOP delivered): state T in /proc/<pid>/stat."""
    stat = Path(f'/proc/{proc.pid}/stat').read_text()
    return stat[stat.rindex(')') + 2] in 'Tt'


@pytest.mark.parametrize('stop_signal', [signal.SIGKILL, signal.SIGSTOP])
def test_a_dead_or_stopped_relay_process_stops_the_spreader_within_the_hardware_timeout(
        probe, tmp_path, stop_signal):
    """The relay process dies (SIGKILL) or hangs (SIGSTOP) while ON, its pin left ON: the
    modelled monostable stops the spreader within hardware_timeout_s of the last
    heartbeat edge, where the relay pin alone would have stayed ON."""
    pins = tmp_path / 'pins.csv'
    proc = relay('-p', f'sim.pin_log:={pins}', '-p', f'hardware_timeout_s:={HARDWARE_TIMEOUT_S}')
    try:
        commands = command_publisher(probe)
        assert probe.wait_for(lambda: keep_on(probe, commands), 10), 'not ON'
        assert probe.wait_for(lambda: latest_state(probe).hardware_watchdog == 'toggling', 2)
        began = time.monotonic()
        while time.monotonic() < began + 1.0:  # ON, renewed like the controller's heartbeat
            commands.publish(stamped(probe, True))
            time.sleep(0.05)
        proc.send_signal(stop_signal)
        stopped = time.monotonic()
        if stop_signal == signal.SIGKILL:
            proc.wait(timeout=10)
        else:
            assert wait_until(lambda: process_stopped(proc), 5), 'SIGSTOP not delivered'
        # the process writes nothing more: its pin timeline is final while it is stopped
        samples = parse_pin_log(pins.read_text())
        end = stopped + 5.0
        last_edge = heartbeat_edges(samples)[-1]
        spreading = spreading_intervals(samples, HARDWARE_TIMEOUT_S, end)
        without_watchdog = spreading_intervals(samples, None, end)
        if stop_signal == signal.SIGSTOP:
            proc.send_signal(signal.SIGCONT)  # it wakes up past the lease: OFF at once
            assert probe.wait_for(lambda: not latest_state(probe).applicator_on, 5)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGCONT)
            code, output = interrupt(proc)
            assert code == 0, output
    assert samples[-1].relay is False, 'the relay pin must have been left ON (low)'
    assert without_watchdog[-1][1] == end, 'without the watchdog the spreader stays ON'
    assert last_edge <= stopped
    start_on, stop_on = spreading[-1]
    assert start_on <= began, 'the spreader ran on while the heartbeat toggled'
    assert stop_on == pytest.approx(last_edge + HARDWARE_TIMEOUT_S)
    assert stop_on - stopped <= HARDWARE_TIMEOUT_S, 'ON past the hardware timeout'


def test_without_heartbeat_hardware_the_relay_warns(probe):
    probe.record('/diagnostics', DiagnosticArray, 50)
    proc = relay('-p', 'sim.heartbeat:=false')
    try:
        commands = command_publisher(probe)

        def warned() -> bool:
            commands.publish(stamped(probe, False))  # a healthy controller's heartbeat
            status = latest_status(probe.messages('/diagnostics'), 'relay_node:')
            return status is not None and status.level == DiagnosticStatus.WARN
        assert probe.wait_for(warned, 10), 'no WARN on /diagnostics'
        assert 'a dead relay process leaves the output at its last level' in \
            latest_status(probe.messages('/diagnostics'), 'relay_node:').message
        assert latest_state(probe).hardware_watchdog == 'absent'
        assert relay_values(probe)['hardware_watchdog'] == 'absent'
    finally:
        code, output = interrupt(proc)
    assert code == 0, output
    assert output.count('no heartbeat output') == 1, output
    assert '[WARN]' in next(line for line in output.splitlines()
                            if 'no heartbeat output' in line)


def test_an_unreadable_output_is_published_as_unknown_with_an_error():
    """relay_node in this process, its sim output made unreadable: the state says
    OUTPUT_UNKNOWN (never OFF) and /diagnostics says ERROR; readable again, OFF and OK."""
    context = Context()
    rclpy.init(context=context)
    try:
        node = RelayNode(context=context)
        listener = rclpy.create_node('unknown_probe', context=context)
        states, arrays = [], []
        listener.create_subscription(ApplicatorState, 'applicator/state', states.append,
                                     STATE_QOS)
        listener.create_subscription(DiagnosticArray, '/diagnostics', arrays.append, 10)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.add_node(listener)

        def spin_until(predicate, timeout: float = 10.0) -> bool:
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline and not predicate():
                executor.spin_once(timeout_sec=0.05)
            return predicate()

        def relay_level() -> int | None:
            status = latest_status(arrays, 'relay_node:')
            return None if status is None else status.level

        def reported_output() -> str | None:
            return latest_values(arrays, 'relay_node:').get('output')

        assert spin_until(lambda: states and relay_level() is not None), 'no state or report'
        node._supervisor._backend.fail_reads = True  # the sim backend's injected failure
        assert spin_until(lambda: states[-1].output == ApplicatorState.OUTPUT_UNKNOWN)
        assert not states[-1].applicator_on and 'read-back failed' in states[-1].fault
        assert spin_until(lambda: reported_output() == 'UNKNOWN'), 'not reported UNKNOWN'
        assert relay_level() == DiagnosticStatus.ERROR
        node._supervisor._backend.fail_reads = False
        assert spin_until(lambda: states[-1].output == ApplicatorState.OUTPUT_OFF)
        assert 'read-back' not in states[-1].fault  # the watchdog's fault (no command) stays
        assert spin_until(lambda: reported_output() == 'OFF')
        executor.shutdown()
        node.destroy_node()
        listener.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.parametrize(('backend', 'expected'), [
    ('gpiod', 'gpiod'), ('comedi', 'comedi'), ('solenoid', "unknown relay backend 'solenoid'"),
])
def test_relay_reports_an_absent_backend_clearly(backend, expected):
    proc = relay('-p', f'backend:={backend}')
    code, out = finish(proc, timeout=30)
    assert code == 1, out
    assert expected in out and 'Traceback' not in out, out


@pytest.mark.parametrize(('param', 'expected'), [
    ('watchdog_s:=5.0', 'watchdog_s must be in (0, 2.0] s on a real clock'),
    ('state_period_s:=0.3', 'state_period_s must be in [0.01, 0.125] s'),
    ('hardware_timeout_s:=0.1', 'state_period_s must be in [0.01, 0.05] s'),
])
def test_relay_refuses_unsafe_limits_at_start_up(param, expected):
    proc = start('applicator_control', 'relay_node', '--ros-args', '-p', param)
    code, out = finish(proc, timeout=30)
    assert code == 1, out
    lines = [line for line in out.splitlines() if '[FATAL]' in line]
    assert len(lines) == 1 and expected in lines[0], out
    assert 'Traceback' not in out, out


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


def test_killing_the_controller_turns_the_relay_off_within_its_lease_or_the_watchdog(probe):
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
        assert latest_state(probe).fault.startswith(('lease', 'watchdog'))  # the first ends it
    finally:
        controller.kill()
        finish(controller)
        code, output = interrupt(relay_proc)
    assert code == 0, output

"""Applicator relay output node (report §3.1), failing safe to OFF.

A digital output closes a solid-state relay in parallel with the Force America "Burst"
switch; it is active-low as wired in the report (the pin is driven low to spread). The
output is OFF at start-up, when no command has arrived for `watchdog_s` of wall time
(also with `use_sim_time` and a stopped clock), on SIGINT or SIGTERM, and on any
exception. The state is published reliable and transient-local, so a
late `ros2 topic echo` still sees the current output.
"""

from __future__ import annotations

from dataclasses import asdict

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time

from applicator_control.errors import ApplicatorControlError
from applicator_control.qos import COMMAND_QOS, STATE_QOS
from applicator_control.relay_backends import RELAY_BACKENDS, make_relay
from applicator_control.relay_supervisor import RelayState, RelaySupervisor
from friction_msgs.msg import ApplicationCommand, ApplicatorState
from snowplow_runtime.diagnostics import ERROR, OK, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

BACKEND_PARAMETERS = {
    'sim': {},
    'gpiod': {'chip_path': '/dev/gpiochip0', 'line_offset': 0},
    'comedi': {'device_path': '/dev/comedi0', 'subdevice': 2, 'channel': 0},
}
"""Per-backend parameters, declared as `<backend>.<name>` with these defaults."""


class RelayNode(Node):
    """Applies ApplicationCommand on/off to the relay output through a supervisor."""

    def __init__(self) -> None:
        super().__init__('relay_node')
        self.declare_parameter('backend', 'sim', ParameterDescriptor(
            description=f'output backend: {", ".join(RELAY_BACKENDS)}', read_only=True))
        self.declare_parameter('active_low', True, ParameterDescriptor(
            description='drive the pin low to spread, as wired in report §3.1',
            read_only=True))
        self.declare_parameter('watchdog_s', 1.0, ParameterDescriptor(
            description='s without a command before the output is forced OFF',
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=60.0)],
            read_only=True))
        self.declare_parameter('state_period_s', 0.1, ParameterDescriptor(
            description='s between ApplicatorState and watchdog checks', read_only=True))
        for backend, params in BACKEND_PARAMETERS.items():
            for name, value in params.items():
                self.declare_parameter(f'{backend}.{name}', value,
                                       ParameterDescriptor(read_only=True))

        backend_name = self.get_parameter('backend').value
        options = {name: self.get_parameter(f'{backend_name}.{name}').value
                   for name in BACKEND_PARAMETERS.get(backend_name, {})}
        backend = make_relay(backend_name, active_low=self.get_parameter('active_low').value,
                             **options)
        self._supervisor = RelaySupervisor(backend, self.get_parameter('watchdog_s').value)
        self._state_pub = self.create_publisher(ApplicatorState, 'applicator/state', STATE_QOS)
        self._diagnostics = DiagnosticsPublisher(self)
        self._hardware_id = ' '.join([backend_name, *map(str, options.values())])
        self._last_published: RelayState | None = None
        self._commands = 0
        self._publish(self._supervisor.start())  # RelayUnavailable propagates to main()
        self.get_logger().info(
            f'relay output on {self._hardware_id} is OFF; '
            f'active_low={backend.active_low}, watchdog {self._supervisor.watchdog_s} s')
        self.create_subscription(ApplicationCommand, 'applicator/command', self._on_command,
                                 COMMAND_QOS)
        period = self.get_parameter('state_period_s').value
        self.create_timer(period, self._tick)
        # The watchdog counts wall time (RelaySupervisor), so it is also checked on the
        # steady clock: with use_sim_time and a stopped /clock the output must still trip
        # OFF, and the executor must still wake up to act on SIGINT and SIGTERM.
        self.create_timer(period, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_command(self, msg: ApplicationCommand) -> None:
        """Apply a command. Its age is its stamp's on this node's clock (the controller and
        the relay share the truck computer's clock, or /clock with use_sim_time); an
        unstamped one (stamp 0, e.g. typed with `ros2 topic pub`) counts as fresh, and the
        watchdog still ends it."""
        self._commands += 1
        stamp = Time.from_msg(msg.header.stamp)
        age = 0.0 if stamp.nanoseconds == 0 else \
            (self.get_clock().now() - stamp).nanoseconds * 1e-9
        state = self._supervisor.command(msg.apply, age)
        if state.stale_commands > self._last_published.stale_commands:
            self.get_logger().warning(
                f'ignored a stale {"ON" if msg.apply else "OFF"} command, {age:.3f} s old '
                f'(watchdog {self._supervisor.watchdog_s} s); {state.stale_commands} so far',
                throttle_duration_sec=1.0)
        self._publish(state)

    def _tick(self) -> None:
        """Every state period of the node's clock: watchdog, state and report."""
        state = self._supervisor.tick()
        self._warn_of_new_fault(state)
        self._publish(state)
        self._report(state)

    def _watch(self) -> None:
        """Every state period of wall time: the watchdog; a change is published at once."""
        state = self._supervisor.tick()
        last = self._last_published
        if last is None or (state.fault, state.applicator_on) != (last.fault, last.applicator_on):
            self._warn_of_new_fault(state)
            self._publish(state)

    def _warn_of_new_fault(self, state: RelayState) -> None:
        if state.fault and (self._last_published is None
                            or state.fault != self._last_published.fault):
            self.get_logger().warning(f'output forced OFF: {state.fault}')

    def _publish(self, state: RelayState) -> None:
        msg = ApplicatorState(
            relay_output=bool(state.output_level), applicator_on=state.applicator_on,
            commanded_on=state.commanded_on,
            last_command_age=-1.0 if state.last_command_age_s is None
            else state.last_command_age_s,
            fault=state.fault, backend=state.backend)
        msg.header.stamp = self.get_clock().now().to_msg()
        self._state_pub.publish(msg)
        self._last_published = state

    def _report(self, state: RelayState) -> None:
        values = {**asdict(state), 'commands_received': self._commands}
        self._diagnostics.publish(self._diagnostics.status(
            'applicator relay', ERROR if state.fault else OK,
            state.fault or ('spreading' if state.applicator_on else 'off'),
            self._hardware_id, values))

    def shutdown_output(self) -> None:
        """Drive OFF and release the output, then publish that final state."""
        state = self._supervisor.shutdown()
        if self.context.ok():
            self._publish(state)
            self._state_pub.wait_for_all_acked(Duration(seconds=1.0))


def main(args: list[str] | None = None) -> None:
    # SIGINT and SIGTERM end run_node's spin with the context still up, so the final OFF
    # state is published before the process exits; whatever ended the spin, the output
    # ends OFF.
    run_node(RelayNode, 'relay_node', (ApplicatorControlError,), args,
             cleanup=RelayNode.shutdown_output)


if __name__ == '__main__':
    main()

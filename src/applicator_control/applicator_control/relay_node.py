"""Applicator relay output node (report §3.1), failing safe to OFF.

A digital output closes a solid-state relay in parallel with the Force America "Burst"
switch; it is active-low as wired in the report (the pin is driven low to spread). An ON
command is a lease until its ``valid_until`` (this node's clock, /clock with
use_sim_time); the output is OFF at start-up, when the lease ends, when no command has
arrived for `watchdog_s` of wall time (also with a stopped /clock), on SIGINT or SIGTERM,
and on any error. A second output toggles every state period while the output reads back
as commanded: the heartbeat of an external watchdog that cuts the relay's enable when this
process dies or hangs (package README). The state is published reliable and
transient-local, so a late `ros2 topic echo` still sees the current output.
"""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.time import Time

from applicator_control.errors import ApplicatorControlError, ConfigurationError
from applicator_control.qos import COMMAND_QOS, STATE_QOS
from applicator_control.relay_backends import RELAY_BACKENDS, make_relay
from applicator_control.relay_supervisor import (
    HARDWARE_TIMEOUT_RANGE_S,
    MAX_SIM_TIME_WATCHDOG_S,
    MAX_WATCHDOG_S,
    MIN_STATE_PERIOD_S,
    Heartbeat,
    Output,
    RelayLimits,
    RelayState,
    RelaySupervisor,
)
from friction_msgs.msg import ApplicationCommand, ApplicatorState
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

BACKEND_PARAMETERS = {
    'sim': {'heartbeat': True, 'pin_log': ''},
    'gpiod': {'chip_path': '/dev/gpiochip0', 'line_offset': 0, 'heartbeat_line_offset': -1},
    'comedi': {'device_path': '/dev/comedi0', 'subdevice': 2, 'channel': 0,
               'heartbeat_channel': -1},
}
"""Per-backend parameters, declared as `<backend>.<name>` with these defaults."""
DEVICE = ('chip_path', 'line_offset', 'heartbeat_line_offset', 'device_path', 'subdevice',
          'channel', 'heartbeat_channel')
"""The backend parameters that name the hardware (the diagnostics' hardware_id)."""

LIMITS = {
    'watchdog_s': (1.0, 's of wall time without a command before the output is forced OFF '
                   f'(at most {MAX_WATCHDOG_S} s; {MAX_SIM_TIME_WATCHDOG_S} s with use_sim_time)',
                   (0.0, MAX_SIM_TIME_WATCHDOG_S)),
    'state_period_s': (0.1, 's between state publications, lease checks and heartbeat '
                       'edges; at most watchdog_s / 4 and hardware_timeout_s / 2',
                       (MIN_STATE_PERIOD_S, MAX_WATCHDOG_S / 4)),
    'hardware_timeout_s': (0.25, 's the external watchdog holds the relay enable after a '
                           'heartbeat edge (its RC or board setting)', HARDWARE_TIMEOUT_RANGE_S),
}
"""The bounded safety parameters (RelayLimits); only watchdog_s may change at runtime."""

HEARTBEAT_ABSENT = 'no heartbeat output: a dead relay process leaves the output at its last level'


class RelayNode(Node):
    """Applies leased ApplicationCommand on/off to the relay output through a supervisor."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('relay_node', **kwargs)
        self.declare_parameter('backend', 'sim', ParameterDescriptor(
            description=f'output backend: {", ".join(RELAY_BACKENDS)}', read_only=True))
        self.declare_parameter('active_low', True, ParameterDescriptor(
            description='drive the pin low to spread, as wired in report §3.1',
            read_only=True))
        for name, (default, description, (low, high)) in LIMITS.items():
            self._declare(name, default, ParameterDescriptor(
                description=description, read_only=name != 'watchdog_s',
                floating_point_range=[FloatingPointRange(from_value=low, to_value=high)]))
        self._declare('diagnostics_period_s', 1.0, ParameterDescriptor(
            description='s between /diagnostics reports', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=10.0)]))
        for backend, params in BACKEND_PARAMETERS.items():
            for name, value in params.items():
                self.declare_parameter(f'{backend}.{name}', value,
                                       ParameterDescriptor(read_only=True))

        backend_name = self.get_parameter('backend').value
        options = {name: self.get_parameter(f'{backend_name}.{name}').value
                   for name in BACKEND_PARAMETERS.get(backend_name, {})}
        backend = make_relay(backend_name, active_low=self.get_parameter('active_low').value,
                             **options)
        self._supervisor = RelaySupervisor(backend, self._limits({}))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._state_pub = self.create_publisher(ApplicatorState, 'applicator/state', STATE_QOS)
        self._diagnostics = DiagnosticsPublisher(self)
        self._hardware_id = ' '.join([backend_name, *(str(value) for name, value in
                                                     options.items() if name in DEVICE)])
        self._last_published: RelayState | None = None
        self._commands = 0
        self._publish(self._supervisor.start())  # RelayUnavailable propagates to main()
        limits = self._supervisor.limits
        self.get_logger().info(
            f'relay output on {self._hardware_id} is OFF; active_low={backend.active_low}, '
            f'watchdog {limits.watchdog_s} s, state period {limits.state_period_s} s')
        if backend.has_heartbeat:
            self.get_logger().info(
                f'heartbeat toggles every {limits.state_period_s} s for an external watchdog '
                f'of {limits.hardware_timeout_s} s')
        else:
            self.get_logger().warning(HEARTBEAT_ABSENT)
        self.create_subscription(ApplicationCommand, 'applicator/command', self._on_command,
                                 COMMAND_QOS)
        self.create_timer(limits.state_period_s, self._tick)
        # The watchdog counts wall time and the heartbeat must keep its hardware's pace, so
        # both run on the steady clock too: with use_sim_time and a stopped /clock the output
        # must still trip OFF, and the executor must still wake up for SIGINT and SIGTERM.
        self.create_timer(limits.state_period_s, self._watch,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_timer(self.get_parameter('diagnostics_period_s').value, self._report)

    def _declare(self, name: str, default: float, descriptor: ParameterDescriptor) -> None:
        """Declare a bounded parameter; a value out of its range or of another type (an
        integer such as `watchdog_s:=2`) is one clear error."""
        try:
            self.declare_parameter(name, default, descriptor)
        except (InvalidParameterTypeException, InvalidParameterValueException) as error:
            raise ConfigurationError(str(error)) from None

    def _limits(self, changed: dict[str, float]) -> RelayLimits:
        values = {name: self.get_parameter(name).value for name in LIMITS}
        return RelayLimits(**{**values, **changed},
                           simulated_time=self.get_parameter('use_sim_time').value)

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changed = {p.name: p.value for p in params if p.name in LIMITS}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            limits = self._limits(changed)
        except (ApplicatorControlError, TypeError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._supervisor.limits = limits
        self.get_logger().info(f'relay limits changed: {changed}')
        return SetParametersResult(successful=True)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg: ApplicationCommand) -> None:
        """Apply a command. Its age is its stamp's on this node's clock (the controller and
        the relay share the truck computer's clock, or /clock with use_sim_time); an
        unstamped one (stamp 0) counts as fresh. An ON needs its lease, `valid_until`."""
        self._commands += 1
        now = self._now()
        stamp = Time.from_msg(msg.header.stamp).nanoseconds * 1e-9
        age = 0.0 if stamp == 0.0 else now - stamp
        before = self._supervisor.snapshot()
        state = self._supervisor.command(
            msg.apply, now, Time.from_msg(msg.valid_until).nanoseconds * 1e-9, age)
        what = 'ON' if msg.apply else 'OFF'
        if state.stale_commands > before.stale_commands:
            self.get_logger().warning(
                f'ignored a stale {what} command, {age:.3f} s old '
                f'(watchdog {self._supervisor.limits.watchdog_s} s); '
                f'{state.stale_commands} so far', throttle_duration_sec=1.0)
        if state.refused_commands > before.refused_commands:
            self.get_logger().warning(
                f'{state.fault}; {state.refused_commands} so far', throttle_duration_sec=1.0)
        self._publish_if_changed(state)

    def _tick(self) -> None:
        """Every state period of the node's clock: lease, watchdog and state."""
        state = self._supervisor.tick(self._now())
        self._warn_of_new_fault(state)
        self._publish(state)

    def _watch(self) -> None:
        """Every state period of wall time: lease, watchdog and the heartbeat edge; a change
        is published at once."""
        self._publish_if_changed(self._supervisor.tick(self._now(), beat=True))

    def _publish_if_changed(self, state: RelayState) -> None:
        last = self._last_published
        if last is None or _key(state) != _key(last):
            self._warn_of_new_fault(state)
            self._publish(state)

    def _warn_of_new_fault(self, state: RelayState) -> None:
        if state.fault and (self._last_published is None
                            or state.fault != self._last_published.fault):
            self.get_logger().warning(f'output forced OFF: {state.fault}')

    def _publish(self, state: RelayState) -> None:
        msg = ApplicatorState(
            output=int(state.output), relay_output=bool(state.output_level),
            applicator_on=state.applicator_on, hardware_watchdog=state.hardware_watchdog,
            commanded_on=state.commanded_on,
            last_command_age=-1.0 if state.last_command_age_s is None
            else state.last_command_age_s,
            fault=state.fault, backend=state.backend)
        msg.header.stamp = self.get_clock().now().to_msg()
        if state.lease_expiry is not None:
            msg.lease_expiry = Time(nanoseconds=round(state.lease_expiry * 1e9),
                                    clock_type=self.get_clock().clock_type).to_msg()
        self._state_pub.publish(msg)
        self._last_published = state

    def _report(self) -> None:
        state = self._supervisor.snapshot()
        if state.output is Output.UNKNOWN or state.fault:
            level, message = ERROR, state.fault or 'output level unknown'
        elif state.hardware_watchdog == Heartbeat.ABSENT:
            level, message = WARN, HEARTBEAT_ABSENT
        else:
            level, message = OK, 'spreading' if state.applicator_on else 'off'
        values = {
            'output': state.output.name, 'output_level': state.output_level,
            'commanded_on': state.commanded_on,
            'lease_expiry': '' if state.lease_expiry is None else f'{state.lease_expiry:.3f}',
            'last_command_age_s': state.last_command_age_s,
            'hardware_watchdog': state.hardware_watchdog,
            'stale_commands': state.stale_commands,
            'refused_commands': state.refused_commands,
            'output_errors': state.output_errors,
            'commands_received': self._commands,
            'watchdog_s': self._supervisor.limits.watchdog_s,
            'hardware_timeout_s': self._supervisor.limits.hardware_timeout_s,
        }
        self._diagnostics.publish(self._diagnostics.status(
            'applicator relay', level, message, self._hardware_id, values))

    def shutdown_output(self) -> None:
        """Drive OFF and release the output, then publish that final state."""
        state = self._supervisor.shutdown()
        if self.context.ok():
            self._publish(state)
            self._state_pub.wait_for_all_acked(Duration(seconds=1.0))


def _key(state: RelayState) -> tuple:
    """What a change of state is: not the ages, nor a renewed lease."""
    return (state.output, state.output_level, state.commanded_on, state.lease_expiry is None,
            state.fault, state.hardware_watchdog)


def main(args: list[str] | None = None) -> None:
    # SIGINT and SIGTERM end run_node's spin with the context still up, so the final OFF
    # state is published before the process exits; whatever ended the spin, the output
    # ends OFF.
    run_node(RelayNode, 'relay_node', (ApplicatorControlError,), args,
             cleanup=RelayNode.shutdown_output)


if __name__ == '__main__':
    main()

"""Applicator controller node: the spot-treatment law of report §3.2, timed by L/V.

Each control period it evaluates the law on the newest friction estimate, low-friction
decision and pavement temperature (`SpotTreatmentControlLaw`). A change of the decision
is a road edge at the friction wheel; `ApplicationScheduler` turns it into a command that
takes effect when the spreader, `wheel_to_spreader_m` behind the wheel, reaches the same
spot (Table 1.1), using the wheel's estimate of when it crossed the change. The current
command is repeated every `heartbeat_period_s`, so the relay's watchdog only trips when
this node stops. A missing or stale temperature or friction estimate means no automatic
application, and an alert on `/diagnostics`. The clock going back (a replay restarted,
`/clock` jumping) stops the applicator and restarts the law and the schedule on the new
time line; a jump either way is a warning on `/diagnostics` for a few seconds. A second
status reports the relay's feedback (`applicator/state`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import time

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import (
    FloatingPointRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Temperature

from applicator_control.application_timing import ApplicationScheduler, TimingConfig
from applicator_control.control_law import (
    ControlDecision,
    ControlInputs,
    ControlLawConfig,
    Reason,
    SpotTreatmentControlLaw,
)
from applicator_control.errors import ApplicatorControlError, InvalidInputError
from applicator_control.qos import COMMAND_QOS, ESTIMATE_QOS, EVENT_QOS, STATE_QOS
from applicator_control.rate_table import RateEntry
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionEstimate,
    SurfaceChangeEvent,
    WheelSamples,
)
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node
from snowplow_runtime.units import fahrenheit_to_celsius

LAW_PARAMETERS = {
    # name: (default, description, range or None)
    'pavement_on_below_f': (15.0, 'degF; spot treatment only below this (report §3.2)',
                            (-60.0, 60.0)),
    'pavement_off_at_f': (16.0, 'degF; cold latch clears at or above this (hysteresis)',
                          (-60.0, 60.0)),
    'mu_on_below': (0.6, 'friction below this is low (report §3.2)', (0.0, 1.0)),
    'mu_off_at': (0.65, 'low-friction latch clears at or above this', (0.0, 1.0)),
    'min_on_s': (1.0, 's; minimum time the applicator stays on', (0.0, 60.0)),
    'max_temperature_age_s': (5.0, 's; an older pavement temperature is stale', (0.1, 600.0)),
}
"""Control-law parameters; they may be changed at runtime (validated as a whole)."""

RELAY_SILENT_S = 1.0
"""s (wall) without an ApplicatorState before the relay feedback is an error."""
CLOCK_GAP_S = 1.0
"""s; a larger step of the clock between two control periods is reported."""
CLOCK_JUMP_REPORTED_S = 3.0
"""s (wall) for which the law's status warns of a clock jump."""


@dataclass
class _LatestEvent:
    low_friction: bool
    change_time: float


def _seconds(stamp: TimeMsg) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


class ControllerNode(Node):
    """Decides application on/off and rate, and when the edge must reach the spreader."""

    def __init__(self) -> None:
        super().__init__('controller_node')
        for name, (default, description, bounds) in LAW_PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, floating_point_range=[FloatingPointRange(
                    from_value=bounds[0], to_value=bounds[1])]))
        self.declare_parameter('material', 'winter_sand', ParameterDescriptor(
            description='MnDOT table column: salt_brine_prewet, salt_blend_prewet, '
                        'dry_salt or winter_sand'))
        self.declare_parameter('condition', 'snow', ParameterDescriptor(
            description='MnDOT weather condition: snow or freezing_rain'))
        self.declare_parameter('trend', 'falling', ParameterDescriptor(
            description='pavement temperature trend: rising, steady or falling'))
        self.declare_parameter('use_detector_decision', True, ParameterDescriptor(
            description='low friction from the change detector (else from mu thresholds)'))
        self.declare_parameter('wheel_to_spreader_m', 6.0, ParameterDescriptor(
            description='m from the friction wheel to the spreader (L of Table 1.1)',
            read_only=True))
        self.declare_parameter('response_s', 0.1, ParameterDescriptor(
            description='s from command to material leaving the spreader', read_only=True))
        self.declare_parameter('estimate_timeout_s', 0.5, ParameterDescriptor(
            description='s; an older friction estimate is invalid', read_only=True))
        self.declare_parameter('control_period_s', 0.01, ParameterDescriptor(
            description='s between evaluations of the law and the schedule', read_only=True))
        self.declare_parameter('heartbeat_period_s', 0.2, ParameterDescriptor(
            description='s between repeats of the current command', read_only=True))

        self._law = SpotTreatmentControlLaw(self._law_config(self._parameter_values()))
        self._scheduler = ApplicationScheduler(TimingConfig(
            wheel_to_spreader_m=self.get_parameter('wheel_to_spreader_m').value,
            response_s=self.get_parameter('response_s').value))
        self._estimate_timeout = self.get_parameter('estimate_timeout_s').value
        self._use_detector = self.get_parameter('use_detector_decision').value
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._estimate: FrictionEstimate | None = None
        self._temperature: Temperature | None = None
        self._event: _LatestEvent | None = None
        self._wheel_on = False         # decision at the wheel
        self._last_edge_time = float('-inf')
        self._command_on = False       # last command sent to the relay
        self._rate: RateEntry | None = None
        self._decision: ControlDecision | None = None
        self._reason = 'start-up: off'
        self._late_edges = 0
        self._rejected_speeds = 0
        self._last_now = -math.inf
        self._clock_jumps = 0
        self._clock_jump: tuple[float, str] | None = None  # (wall time, what happened)
        self._relay_state: ApplicatorState | None = None
        self._relay_seen = time.monotonic()  # wall time of the newest state (or start-up)

        self._command_pub = self.create_publisher(
            ApplicationCommand, 'applicator/command', COMMAND_QOS)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 ESTIMATE_QOS)
        self.create_subscription(SurfaceChangeEvent, 'friction/surface_event',
                                 self._on_event, EVENT_QOS)
        self.create_subscription(Temperature, 'roadwatch/pavement_temperature',
                                 self._on_temperature, qos_profile_sensor_data)
        self.create_subscription(WheelSamples, 'friction_wheel/samples', self._on_samples,
                                 qos_profile_sensor_data)
        self.create_subscription(ApplicatorState, 'applicator/state', self._on_relay_state,
                                 STATE_QOS)
        self.create_timer(self.get_parameter('control_period_s').value, self._control)
        self.create_timer(self.get_parameter('heartbeat_period_s').value, self._heartbeat)
        self.create_timer(1.0, self._report)

    # --- parameters -------------------------------------------------------------------
    def _parameter_values(self) -> dict[str, object]:
        names = [*LAW_PARAMETERS, 'material', 'condition', 'trend']
        return {name: self.get_parameter(name).value for name in names}

    @staticmethod
    def _law_config(values: dict[str, object]) -> ControlLawConfig:
        return ControlLawConfig(
            temp_on_c=fahrenheit_to_celsius(values['pavement_on_below_f']),
            temp_off_c=fahrenheit_to_celsius(values['pavement_off_at_f']),
            mu_on=values['mu_on_below'], mu_off=values['mu_off_at'],
            min_on_s=values['min_on_s'], max_temp_age_s=values['max_temperature_age_s'],
            material=values['material'], condition=values['condition'],
            trend=values['trend'])

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        values = self._parameter_values()
        changed = {p.name: p.value for p in params if p.name in values}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            law = SpotTreatmentControlLaw(self._law_config({**values, **changed}))
        except (ApplicatorControlError, TypeError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._law = law  # a new law starts with its latches cleared: the next edge is fresh
        self.get_logger().info(f'control law parameters changed: {changed}')
        return SetParametersResult(successful=True)

    # --- inputs -----------------------------------------------------------------------
    def _on_estimate(self, msg: FrictionEstimate) -> None:
        self._estimate = msg

    def _on_event(self, msg: SurfaceChangeEvent) -> None:
        self._event = _LatestEvent(msg.low_friction, _seconds(msg.change_stamp))

    def _on_temperature(self, msg: Temperature) -> None:
        self._temperature = msg

    def _on_samples(self, msg: WheelSamples) -> None:
        if not len(msg.speed) or not msg.sample_rate > 0.0:
            return
        last = _seconds(msg.header.stamp) + (len(msg.speed) - 1) / msg.sample_rate
        try:
            self._scheduler.add_speed(last, float(msg.speed[-1]))
        except InvalidInputError as error:  # NaN speed, time going backwards: skip it
            self._rejected_speeds += 1
            self.get_logger().warning(f'speed sample skipped: {error}',
                                      throttle_duration_sec=5.0)

    def _on_relay_state(self, msg: ApplicatorState) -> None:
        self._relay_state = msg
        self._relay_seen = time.monotonic()

    # --- control ----------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _inputs(self, now: float) -> ControlInputs:
        estimate, temperature = self._estimate, self._temperature
        mu, mu_valid = float('nan'), False
        if estimate is not None and len(estimate.mu) and estimate.sample_rate > 0.0:
            last = _seconds(estimate.header.stamp) + (len(estimate.mu) - 1) \
                / estimate.sample_rate  # the newest sample of the batch
            mu = float(estimate.mu[-1])
            mu_valid = bool(estimate.valid[-1]) and now - last <= self._estimate_timeout
        pavement_c, age = None, float('inf')
        if temperature is not None:
            pavement_c = temperature.temperature
            age = now - _seconds(temperature.header.stamp)
        low_friction = None
        if self._use_detector:
            low_friction = self._event.low_friction if self._event is not None else False
        return ControlInputs(t=now, mu=mu, mu_valid=mu_valid, pavement_temp_c=pavement_c,
                             temp_age_s=age, low_friction=low_friction)

    def _control(self) -> None:
        now = self._now()
        if now < self._last_now:
            self._restart_time_line(self._last_now - now, now)
        elif now - self._last_now > CLOCK_GAP_S and self._last_now > 0.0:  # 0: no /clock yet
            what = (f'clock went forward {now - self._last_now:.3f} s (a /clock jump, or '
                    'this node was not running)')
            self.get_logger().warning(what)
            self._clock_jump = (time.monotonic(), what)
        self._last_now = now
        try:
            decision = self._law.step(self._inputs(now))
        except InvalidInputError as error:  # e.g. a NaN time: stay as we are
            self.get_logger().warning(f'control step skipped: {error}',
                                      throttle_duration_sec=5.0)
            return
        self._decision = decision
        if decision.apply:
            self._rate = decision.rate
        if decision.apply != self._wheel_on:
            self._submit_edge(decision, now)
        for edge in self._scheduler.poll(now):
            self._command_on = edge.on
            self._reason = self._edge_reason(edge.on, decision)
            if edge.late:
                self._late_edges += 1
                self.get_logger().warning(
                    f'too fast to treat the spot exactly: {edge.missed_m + edge.overrun_m:.2f}'
                    f' m {"missed" if edge.on else "over-treated"}')
            self._publish(edge.on, edge.effect_time, edge.late,
                          edge.missed_m + edge.overrun_m)

    def _submit_edge(self, decision: ControlDecision, now: float) -> None:
        """Hand a wheel-side edge to the scheduler, timed from when the wheel crossed it."""
        wheel_time = now
        event = self._event
        caused_by_event = decision.reason in (Reason.APPLY, Reason.FRICTION_OK)
        if caused_by_event and event is not None and event.low_friction == decision.apply:
            wheel_time = min(now, event.change_time)
        wheel_time = max(wheel_time, self._last_edge_time)  # edges stay in road order
        for crossed in dict.fromkeys((wheel_time, now)):  # the crossing, else the decision
            try:
                self._scheduler.submit_edge(decision.apply, now, wheel_time=crossed)
            except InvalidInputError as error:
                problem = str(error)
                continue
            self._wheel_on = decision.apply
            self._last_edge_time = crossed
            return
        if decision.apply:  # no usable speed yet: the spot cannot be placed; retried
            self.get_logger().warning(f'cannot time the application ({problem}); waiting',
                                      throttle_duration_sec=5.0)
            return
        # An OFF edge never waits for the schedule: stop now and start a fresh schedule.
        self.get_logger().warning(f'cannot time the stop ({problem}); stopping now')
        self._scheduler = ApplicationScheduler(self._scheduler.config)
        self._wheel_on = self._command_on = False
        self._last_edge_time = float('-inf')
        self._reason = self._edge_reason(False, decision)
        self._publish(False, now, late=True, lost_length=0.0)

    def _restart_time_line(self, back_s: float, now: float) -> None:
        """The clock went back: what was received and scheduled belongs to the old time
        line, so stop the applicator and start the law and the schedule afresh."""
        what = f'clock went back {back_s:.3f} s: applicator stopped, control restarted'
        self.get_logger().warning(what)
        self._clock_jumps += 1
        self._clock_jump = (time.monotonic(), what)
        self._law.reset()
        self._scheduler = ApplicationScheduler(self._scheduler.config)
        self._estimate = self._temperature = None  # stamped on the old time line
        self._wheel_on = self._command_on = False
        self._last_edge_time = float('-inf')
        self._reason = f'stop: {what}'
        self._publish(False, now, late=True, lost_length=0.0)

    @staticmethod
    def _edge_reason(on: bool, decision: ControlDecision) -> str:
        if on:
            return f'spot treatment: {decision.detail}'
        return f'stop: {decision.reason.value}: {decision.detail}'

    def _heartbeat(self) -> None:
        self._publish(self._command_on, self._now(), late=False, lost_length=0.0)

    def _publish(self, on: bool, effect_time: float, late: bool, lost_length: float) -> None:
        rate = self._rate if on else None
        msg = ApplicationCommand(
            apply=on, material=self._law.config.material.value, reason=self._reason,
            rate_lb_per_lane_mile=rate.default_lb_per_lane_mile if rate else 0.0,
            rate_lb_per_two_lane_mile=rate.default_lb_per_two_lane_mile if rate else 0.0,
            late=late, lost_length=lost_length)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.effective_time = Time(nanoseconds=round(effect_time * 1e9)).to_msg()
        self._command_pub.publish(msg)

    def _report(self) -> None:
        decision = self._decision
        if decision is None:
            return
        jump = self._clock_jump
        jumped = jump[1] if jump is not None \
            and time.monotonic() - jump[0] <= CLOCK_JUMP_REPORTED_S else ''
        if decision.alert:
            level = ERROR
            message = '; '.join(filter(None, (
                f'no automatic application: {decision.detail}', jumped)))
        elif jumped:
            level, message = WARN, jumped
        elif decision.rate_unavailable:
            level, message = WARN, decision.rate_unavailable
        else:
            level, message = OK, decision.detail
        values = {
            'decision': decision.reason.value, 'apply_at_wheel': self._wheel_on,
            'command_on': self._command_on, 'cold': decision.cold,
            'low_friction': decision.low_friction, 'pending_edges': self._scheduler.pending,
            'late_edges': self._late_edges, 'rejected_speed_samples': self._rejected_speeds,
            'clock_jumps_back': self._clock_jumps,
            'missed_length_m': f'{self._scheduler.cumulative_missed_m:.2f}',
            'overrun_length_m': f'{self._scheduler.cumulative_overrun_m:.2f}',
        }
        self._diagnostics.publish(
            self._diagnostics.status('applicator control law', level, message, 'applicator',
                                     values),
            self._relay_feedback())

    def _relay_feedback(self) -> DiagnosticStatus:
        """Whether the relay reports, and its fault: the node that drives the output."""
        state, silence = self._relay_state, time.monotonic() - self._relay_seen
        if silence > RELAY_SILENT_S:
            level = ERROR
            message = f'no state from the relay for {silence:.1f} s'
        elif state is None:
            level, message = WARN, 'waiting for the relay state'
        elif state.fault:
            level, message = WARN, f'relay fault: {state.fault}'
        else:
            level, message = OK, \
                'relay spreading' if state.applicator_on else 'relay off'
        values = {'relay_state_age_s': f'{silence:.3f}',
                  'relay_on': state is not None and state.applicator_on}
        return self._diagnostics.status('relay feedback', level, message, 'applicator', values)


def main(args: list[str] | None = None) -> None:
    run_node(ControllerNode, 'controller_node', (ApplicatorControlError,), args)


if __name__ == '__main__':
    main()

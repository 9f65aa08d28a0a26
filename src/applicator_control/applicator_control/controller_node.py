"""Applicator controller node: the spot-treatment law of report §3.2, timed by L/V.

ROS glue around `ControllerCore`: it feeds the core the newest friction estimate, the
change detector's decision (`friction/decision`), the pavement temperature and the speed,
steps it every `control_period_s` and publishes its commands on `applicator/command`.
The current command is repeated every `heartbeat_period_s` with its lease renewed from
the inputs, so the relay switches OFF by itself when this node or any input stops. A
fault switches OFF at once and raises an alert on `/diagnostics`; a clock jump or a
stall restarts control and warns. A second status reports the relay's feedback.

The operator chooses the mode (`~/set_mode`, or the `mode` parameter): `automatic`,
`advisory` (the law runs, the commands stay OFF) or `off`; `~/manual_blast` spreads for
`manual_blast_s` whatever the friction. The mode is kept in `mode_state_file` (when set)
and read back at start-up; `applicator/controller_status` (latched) and a third status
on /diagnostics show the mode, what the law would do and every request.

Off by default (`fleet_hint_max_age_s` 0), another truck's low-friction report on
`fleet/low_friction_ahead` (from `fleet_link_node`) counts as low friction where the
truck's `gnss/fix` is within `fleet_hint_distance_m` of it; see `fleet_hint`.
"""

from __future__ import annotations

import math
from pathlib import Path
import time

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import (
    FloatingPointRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import NavSatFix, NavSatStatus, Temperature
from std_srvs.srv import Trigger

from applicator_control.application_timing import TimingConfig
from applicator_control.control_law import ControlLawConfig, SpotTreatmentControlLaw
from applicator_control.controller_core import (
    Command,
    ControllerCore,
    Freshness,
    OperatorStatus,
)
from applicator_control.errors import (
    ApplicatorControlError,
    ConfigurationError,
    InvalidInputError,
    UnknownNameError,
)
from applicator_control.fleet_hint import FleetHint, HintConfig
from applicator_control.mode_store import load_mode, save_mode
from applicator_control.operator_modes import (
    MAX_BLAST_S,
    BlastConfig,
    Mode,
    RequestResult,
    parse_mode,
)
from applicator_control.qos import (
    COMMAND_QOS,
    DECISION_QOS,
    ESTIMATE_QOS,
    HINT_QOS,
    STATE_QOS,
)
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    ControllerStatus,
    FrictionEstimate,
    TreatmentSegment,
    WheelSamples,
)
from friction_msgs.msg import FrictionDecision as FrictionDecisionMsg
from friction_msgs.srv import SetMode
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.friction_decision import (
    MU_OFF_AT,
    MU_ON_BELOW,
    FrictionDecision,
    rule_mismatch,
)
from snowplow_runtime.node_main import run_node
from snowplow_runtime.units import fahrenheit_to_celsius

LAW_PARAMETERS = {
    # name: (default, description, range)
    'pavement_on_below_f': (15.0, 'degF; spot treatment only below this (report §3.2)',
                            (-60.0, 60.0)),
    'pavement_off_at_f': (16.0, 'degF; cold latch clears at or above this (hysteresis)',
                          (-60.0, 60.0)),
    'mu_on_below': (MU_ON_BELOW, 'friction below this is low (report §3.2)', (0.0, 1.0)),
    'mu_off_at': (MU_OFF_AT, 'low-friction latch clears at or above this', (0.0, 1.0)),
    'min_on_s': (1.0, 's; minimum time the applicator stays on', (0.0, 10.0)),
    'max_temperature_age_s': (5.0, 's; an older pavement temperature is stale', (0.5, 10.0)),
}
"""Control-law parameters; they may be changed at runtime (validated as a whole)."""

TIMING_PARAMETERS = {
    # name: (default, description, range); read-only
    'wheel_to_spreader_m': (6.0, 'm from the friction wheel to the spreader (L of Table 1.1)',
                            (0.5, 30.0)),
    'response_s': (0.1, 's from command to material leaving the spreader', (0.0, 2.0)),
    'estimate_timeout_s': (0.5, 's; an older friction estimate is invalid', (0.05, 1.0)),
    'decision_timeout_s': (0.5, 's; an older friction decision is invalid', (0.05, 1.0)),
    'stall_s': (0.5, 's; a longer step between control periods (a stall, a /clock jump) '
                'stops the applicator and restarts control', (0.1, 2.0)),
    'control_period_s': (0.01, 's between evaluations of the law and the schedule',
                         (0.001, 0.05)),
    'heartbeat_period_s': (0.2, 's between repeats of the current command (at most a '
                           'quarter of the relay watchdog)', (0.02, 0.25)),
    'manual_blast_s': (5.0, 's a manual blast spreads for, per press', (0.5, MAX_BLAST_S)),
    'fleet_hint_max_age_s': (0.0, 's; another truck\'s low-friction report this recent may '
                             'drive spreading; 0: fleet hints off', (0.0, 7200.0)),
    'fleet_hint_distance_m': (15.0, 'm from the truck\'s fix to a reported spot within '
                              'which it counts as low friction at the wheel', (1.0, 100.0)),
    'fleet_hint_fix_timeout_s': (2.0, 's; an older GNSS fix ends any hint-driven spreading',
                                 (0.1, 10.0)),
}
"""Safety timing and geometry: bounded, set at start-up only."""

RELAY_SILENT_S = 1.0
"""s (wall) without an ApplicatorState before the relay feedback is an error."""
CLOCK_JUMP_REPORTED_S = 3.0
"""s (wall) for which the law's status warns of a clock jump."""
DECISIONS = {FrictionDecisionMsg.DECISION_UNKNOWN: FrictionDecision.UNKNOWN,
             FrictionDecisionMsg.DECISION_HIGH: FrictionDecision.HIGH,
             FrictionDecisionMsg.DECISION_LOW: FrictionDecision.LOW}


def _seconds(stamp: TimeMsg) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def _bounded(description: str, bounds: tuple[float, float], read_only: bool
             ) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, read_only=read_only, floating_point_range=[
            FloatingPointRange(from_value=bounds[0], to_value=bounds[1])])


class ControllerNode(Node):
    """Decides application on/off and rate, and when the edge must reach the spreader."""

    def __init__(self) -> None:
        super().__init__('controller_node')
        try:
            self._declare_parameters()
        except ParameterException as error:
            raise ConfigurationError(f'bad parameter: {error}') from None
        p = self.get_parameter
        self._state_file = Path(p('mode_state_file').value) if p('mode_state_file').value \
            else None
        mode = self._start_mode()
        self._core = ControllerCore(
            SpotTreatmentControlLaw(self._law_config(self._parameter_values())),
            TimingConfig(wheel_to_spreader_m=p('wheel_to_spreader_m').value,
                         response_s=p('response_s').value),
            Freshness(estimate_s=p('estimate_timeout_s').value,
                      decision_s=p('decision_timeout_s').value, stall_s=p('stall_s').value),
            use_detector=p('use_detector_decision').value, mode=mode,
            blast=BlastConfig(duration_s=p('manual_blast_s').value,
                              lease_s=p('estimate_timeout_s').value),
            hints=HintConfig(max_age_s=p('fleet_hint_max_age_s').value,
                             distance_m=p('fleet_hint_distance_m').value,
                             fix_timeout_s=p('fleet_hint_fix_timeout_s').value))
        self._syncing_mode = False  # the node itself sets `mode` after a service request
        self._rule_mismatch = ''  # the detector decides by another §3.2 rule than ours
        self._status_key: tuple | None = None
        if mode.value != p('mode').value:
            self.set_parameters([Parameter('mode', value=mode.value)])
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(f'mode {mode.value} at start-up')
        self._rejected_speeds = 0
        self._jumps_seen = 0
        self._clock_jump: tuple[float, str] | None = None  # (wall time, what happened)
        self._relay_state: ApplicatorState | None = None
        self._relay_seen = time.monotonic()  # wall time of the newest state (or start-up)

        self._command_pub = self.create_publisher(
            ApplicationCommand, 'applicator/command', COMMAND_QOS)
        self._status_pub = self.create_publisher(
            ControllerStatus, 'applicator/controller_status', STATE_QOS)
        self.create_service(SetMode, '~/set_mode', self._on_set_mode)
        self.create_service(Trigger, '~/manual_blast', self._on_manual_blast)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 ESTIMATE_QOS)
        self.create_subscription(FrictionDecisionMsg, 'friction/decision', self._on_decision,
                                 DECISION_QOS)
        self.create_subscription(Temperature, 'roadwatch/pavement_temperature',
                                 self._on_temperature, qos_profile_sensor_data)
        self.create_subscription(WheelSamples, 'friction_wheel/samples', self._on_samples,
                                 qos_profile_sensor_data)
        self.create_subscription(ApplicatorState, 'applicator/state', self._on_relay_state,
                                 STATE_QOS)
        self._rejected_hints = 0
        if self._core.hints.config.enabled:
            self.create_subscription(TreatmentSegment, 'fleet/low_friction_ahead',
                                     self._on_hint, HINT_QOS)
            self.create_subscription(NavSatFix, 'gnss/fix', self._on_fix,
                                     qos_profile_sensor_data)
            self.get_logger().info(
                f'fleet hints on: reports up to {p("fleet_hint_max_age_s").value:g} s old, '
                f'within {p("fleet_hint_distance_m").value:g} m')
        self.create_timer(p('control_period_s').value, self._control)
        self.create_timer(p('heartbeat_period_s').value, self._heartbeat)
        self.create_timer(1.0, self._report)

    # --- parameters -------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        for name, (default, description, bounds) in LAW_PARAMETERS.items():
            self.declare_parameter(name, default, _bounded(description, bounds, False))
        for name, (default, description, bounds) in TIMING_PARAMETERS.items():
            self.declare_parameter(name, default, _bounded(description, bounds, True))
        self.declare_parameter('material', 'winter_sand', ParameterDescriptor(
            description='MnDOT table column: salt_brine_prewet, salt_blend_prewet, '
                        'dry_salt or winter_sand'))
        self.declare_parameter('condition', 'snow', ParameterDescriptor(
            description='MnDOT weather condition: snow or freezing_rain'))
        self.declare_parameter('trend', 'falling', ParameterDescriptor(
            description='pavement temperature trend: rising, steady or falling'))
        self.declare_parameter('use_detector_decision', True, ParameterDescriptor(
            description='low friction from the change detector (else from mu thresholds)',
            read_only=True))
        self.declare_parameter('mode', Mode.AUTOMATIC.value, ParameterDescriptor(
            description='automatic | advisory | off; at start-up the mode state file, when '
                        'there is one, wins'))
        self.declare_parameter('mode_state_file', '', ParameterDescriptor(
            description='file keeping the mode across restarts; empty: not kept',
            read_only=True))

    def _start_mode(self) -> Mode:
        """The saved mode, else the `mode` parameter; a damaged state file is set aside
        (renamed *.bad) and reported, and the parameter decides."""
        try:
            default = parse_mode(self.get_parameter('mode').value)
        except UnknownNameError as error:
            raise ConfigurationError(str(error)) from None
        if self._state_file is None:
            return default
        try:
            saved = load_mode(self._state_file)
        except ConfigurationError as error:
            aside = self._state_file.with_name(self._state_file.name + '.bad')
            self._state_file.replace(aside)
            self.get_logger().error(f'{error}; kept as {aside}, mode {default.value}')
            return default
        return default if saved is None else saved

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
        for param in params:
            if param.name == 'mode' and not self._syncing_mode:
                result = self._request_mode(str(param.value), 0, 'parameter')
                if not result.success:
                    return SetParametersResult(successful=False, reason=result.message)
        values = self._parameter_values()
        changed = {p.name: p.value for p in params if p.name in values}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            law = SpotTreatmentControlLaw(self._law_config({**values, **changed}))
        except (ApplicatorControlError, TypeError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._core.replace_law(law)
        self.get_logger().info(f'control law parameters changed: {changed}')
        return SetParametersResult(successful=True)

    # --- the operator ---------------------------------------------------------------
    def _on_set_mode(self, request: SetMode.Request, response: SetMode.Response
                     ) -> SetMode.Response:
        result = self._request_mode(request.mode, request.request_id, 'service')
        if result.success and not result.duplicate and result.mode.value != \
                self.get_parameter('mode').value:
            self._syncing_mode = True
            try:
                self.set_parameters([Parameter('mode', value=result.mode.value)])
            finally:
                self._syncing_mode = False
        response.success, response.message = result.success, result.message
        response.mode = result.mode.value
        return response

    def _request_mode(self, name: str, request_id: int, via: str) -> RequestResult:
        """Apply one mode request, log it, save the mode and publish what changed."""
        result, commands = self._core.set_mode(name, request_id, self._now())
        for command in commands:
            self._publish(command)
        log = self.get_logger()
        what = f'mode request {request_id} via {via}: {name!r}: {result.message}'
        if result.duplicate:
            log.warning(f'{what} (a repeat: answered again, not applied again)')
        elif not result.success:
            log.warning(what)
        else:
            log.info(what)
            if self._state_file is not None:
                try:
                    save_mode(self._state_file, result.mode, request_id)
                except OSError as error:
                    log.error(f'mode {result.mode.value} not saved: {error}')
                    result = RequestResult(True, f'{result.message} (not saved: {error})',
                                           result.mode)
        self._publish_status()
        return result

    def _on_manual_blast(self, _request: Trigger.Request, response: Trigger.Response
                         ) -> Trigger.Response:
        result, commands = self._core.manual_blast(self._now())
        for command in commands:
            self._publish(command)
        (self.get_logger().info if result.success else self.get_logger().warning)(
            f'manual blast press {self._core.counts.blast_presses}: {result.message}')
        self._publish_status()
        response.success, response.message = result.success, result.message
        return response

    def _publish_status(self) -> None:
        status: OperatorStatus = self._core.status(self._now())
        msg = ControllerStatus(
            mode=status.mode.value, would_apply=status.would_apply,
            command_on=status.command_on, reason=status.reason,
            blast_remaining_s=status.blast_remaining_s,
            last_request_id=status.last_request_id,
            blast_presses=self._core.counts.blast_presses,
            rate_lb_per_lane_mile=status.rate.default_lb_per_lane_mile if status.rate else 0.0,
            fleet_hint_active=status.hint_active)
        if status.hint is not None:
            msg.fleet_hint_truck = status.hint.hint.truck
            msg.fleet_hint_age_s = status.hint.age_s
            msg.fleet_hint_distance_m = status.hint.distance_m
        msg.header.stamp = self.get_clock().now().to_msg()
        self._status_key = (status.mode, status.would_apply, status.command_on, status.reason)
        self._status_pub.publish(msg)

    # --- inputs -----------------------------------------------------------------------
    def _on_estimate(self, msg: FrictionEstimate) -> None:
        if not len(msg.mu) or not msg.sample_rate > 0.0:
            return
        last = _seconds(msg.header.stamp) + (len(msg.mu) - 1) / msg.sample_rate
        self._core.on_estimate(last, float(msg.mu[-1]), bool(msg.valid[-1]))

    def _on_decision(self, msg: FrictionDecisionMsg) -> None:
        decision = DECISIONS.get(msg.decision, FrictionDecision.UNKNOWN)
        reason = msg.reason if msg.decision in DECISIONS else \
            f'decision value {msg.decision} is not known'
        self._core.on_decision(_seconds(msg.header.stamp), decision,
                               _seconds(msg.change_stamp), reason)
        p = self.get_parameter
        self._rule_mismatch = rule_mismatch(
            (msg.mu_on_below, msg.mu_off_at), (p('mu_on_below').value, p('mu_off_at').value)
        ) if p('use_detector_decision').value else ''

    def _on_temperature(self, msg: Temperature) -> None:
        self._core.on_temperature(_seconds(msg.header.stamp), msg.temperature)

    def _on_samples(self, msg: WheelSamples) -> None:
        if not len(msg.speed) or not msg.sample_rate > 0.0:
            return
        last = _seconds(msg.header.stamp) + (len(msg.speed) - 1) / msg.sample_rate
        try:
            self._core.on_speed(last, float(msg.speed[-1]))
        except InvalidInputError as error:  # NaN speed, time going backwards: skip it
            self._rejected_speeds += 1
            self.get_logger().warning(f'speed sample skipped: {error}',
                                      throttle_duration_sec=5.0)

    def _on_fix(self, msg: NavSatFix) -> None:
        if msg.status.status >= NavSatStatus.STATUS_FIX:
            self._core.on_fix(_seconds(msg.header.stamp), msg.latitude, msg.longitude)

    def _on_hint(self, msg: TreatmentSegment) -> None:
        """A report's end (epoch) is placed on this node's clock by its age now."""
        age = max(0.0, time.time() - _seconds(msg.end_time))
        mu = msg.mu_min if math.isfinite(msg.mu_min) else msg.mu_mean
        truck = msg.shift.split('/', 1)[0]
        try:
            if not mu < self._core.law.config.mu_on:
                raise InvalidInputError(f'friction {mu} is not low')
            self._core.on_hint(FleetHint(truck, self._now() - age,
                                         tuple(zip(msg.latitude, msg.longitude, strict=True)),
                                         mu))
        except (InvalidInputError, ValueError) as error:
            self._rejected_hints += 1
            self.get_logger().warning(f'fleet hint from {truck!r} not used: {error}',
                                      throttle_duration_sec=5.0)

    def _on_relay_state(self, msg: ApplicatorState) -> None:
        self._relay_state = msg
        self._relay_seen = time.monotonic()

    # --- control ----------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _control(self) -> None:
        try:
            commands = self._core.step(self._now())
        except InvalidInputError as error:  # e.g. a NaN time: stay as we are
            self.get_logger().warning(f'control step skipped: {error}',
                                      throttle_duration_sec=5.0)
            return
        if self._core.clock_jumps != self._jumps_seen:
            self._jumps_seen = self._core.clock_jumps
            self._clock_jump = (time.monotonic(), self._core.last_jump)
            self.get_logger().warning(self._core.last_jump)
        for command in commands:
            if command.late and command.lost_length_m > 0.0:
                self.get_logger().warning(
                    f'too fast to treat the spot exactly: {command.lost_length_m:.2f} m '
                    f'{"missed" if command.on else "over-treated"}')
            self._publish(command)
        status = self._core.status(self._now())
        if (status.mode, status.would_apply, status.command_on, status.reason) \
                != self._status_key:
            self._publish_status()

    def _heartbeat(self) -> None:
        for command in self._core.heartbeat(self._now()):
            self._publish(command)
        self._publish_status()

    def _publish(self, command: Command) -> None:
        rate = command.rate
        msg = ApplicationCommand(
            apply=command.on, material=self._core.law.config.material.value,
            reason=command.reason,
            rate_lb_per_lane_mile=rate.default_lb_per_lane_mile if rate else 0.0,
            rate_lb_per_two_lane_mile=rate.default_lb_per_two_lane_mile if rate else 0.0,
            late=command.late, lost_length=command.lost_length_m)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.effective_time = Time(nanoseconds=round(command.effect_time * 1e9)).to_msg()
        if command.on:
            msg.valid_until = Time(nanoseconds=max(0, round(command.valid_until * 1e9))).to_msg()
        self._command_pub.publish(msg)

    def _report(self) -> None:
        core = self._core
        decision = core.decision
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
        elif self._rule_mismatch:
            level, message = WARN, self._rule_mismatch
        else:
            level, message = OK, decision.detail
        scheduler = core.scheduler
        values = {
            'decision': decision.reason.value, 'apply_at_wheel': core.wheel_on,
            'command_on': core.command_on, 'cold': decision.cold,
            'low_friction': decision.low_friction, 'pending_edges': scheduler.pending,
            'late_edges': core.late_edges, 'rejected_speed_samples': self._rejected_speeds,
            'clock_jumps': core.clock_jumps,
            'lease_left_s': f'{max(0.0, core.command_lease(self._now()) - self._now()):.3f}'
            if core.command_on else '',
            'missed_length_m': f'{scheduler.cumulative_missed_m:.2f}',
            'overrun_length_m': f'{scheduler.cumulative_overrun_m:.2f}',
        }
        if core.hints.config.enabled:
            values.update(fleet_hints=len(core.hints), rejected_fleet_hints=self._rejected_hints)
        self._diagnostics.publish(
            self._diagnostics.status('applicator control law', level, message, 'applicator',
                                     values),
            self._relay_feedback(), self._operator_report())

    def _operator_report(self) -> DiagnosticStatus:
        """The mode and every request of the operator."""
        core = self._core
        status = core.status(self._now())
        level = WARN if status.mode is Mode.OFF else OK
        message = f'mode {status.mode.value}: {status.reason}'
        counts = core.counts
        values = {'mode': status.mode.value, 'would_apply': status.would_apply,
                  'blasting': core.blasting,
                  'blast_remaining_s': f'{status.blast_remaining_s:.1f}',
                  'mode_changes': counts.mode_changes, 'mode_requests': counts.mode_requests,
                  'duplicate_requests': counts.duplicate_requests,
                  'rejected_requests': counts.rejected_requests,
                  'last_request_id': status.last_request_id,
                  'blast_presses': counts.blast_presses,
                  'blasts_refused': counts.blasts_refused}
        return self._diagnostics.status('operator', level, message, 'applicator', values)

    def _relay_feedback(self) -> DiagnosticStatus:
        """Whether the relay reports, and its fault: the node that drives the output."""
        state, silence = self._relay_state, time.monotonic() - self._relay_seen
        if silence > RELAY_SILENT_S:
            level = ERROR
            message = f'no state from the relay for {silence:.1f} s'
        elif state is None:
            level, message = WARN, 'waiting for the relay state'
        elif state.output == ApplicatorState.OUTPUT_UNKNOWN:
            level, message = ERROR, f'relay output unknown: {state.fault}'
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

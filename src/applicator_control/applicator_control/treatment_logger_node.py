"""Treatment logger node: where the material went, written while driving.

Cuts the drive into road segments (`treatment_record.segmenter`) from the friction
estimate's samples, the change detector's decision, the RoadWatch temperatures, the
commands, the relay's real state and the GNSS fix, and appends each finished segment to
the shift's GeoPackage (one durable transaction per segment: a power cut loses at most
the last one; a restarted logger appends to the same file). Each segment is published on
`treatment/segment`; the pounds placed so far in the shift, latched, on
`treatment/material` and in /diagnostics. Without a fix the record goes on with empty
positions and the "no fix" flag; road distance always comes from the speed. It spins on
rclpy's EventsExecutor: 72 messages/s cost less than half the SingleThreadedExecutor's CPU.
"""

from __future__ import annotations

from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
import shutil
import sqlite3
import time

from builtin_interfaces.msg import Time as TimeMsg
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.time import Time
from sensor_msgs.msg import NavSatFix, NavSatStatus, Temperature

from applicator_control.errors import ApplicatorControlError, ConfigurationError, RecordError
from applicator_control.treatment_record.accounting import MaterialAccount
from applicator_control.treatment_record.geopackage import TreatmentRecord
from applicator_control.treatment_record.segmenter import (
    Decision,
    Flag,
    RelayReading,
    Segmenter,
    SegmenterConfig,
    SegmentRecord,
)
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    MaterialTotals,
    TreatmentSegment,
)
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node, spin_until_signal

SEGMENT_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
"""treatment/segment: every finished segment, for a forwarder off the truck."""
TOTALS_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""treatment/material: the shift's totals, latched for a late subscriber."""
INPUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
"""friction/estimate and applicator/command, reliable as offered, with 25 s of batches of
room: a logger held up by a slow commit (one durable sync per segment) or starved of CPU
catches up instead of dropping samples."""
STATE_INPUT_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""applicator/state as the relay offers it (latched), with room for every edge while a
commit to the record file holds the executor up."""
DECISION_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
"""friction/decision: stamped state at a fixed rate; best effort matches any publisher."""

SEGMENTER_PARAMETERS = {
    # name: (default, description, range, may change at runtime)
    'segment_length_m': (10.0, 'm of road per segment', (0.5, 10000.0), True),
    'max_segment_s': (30.0, 's; a segment also ends after this long (a stop)',
                      (1.0, 3600.0), True),
    'temperature_timeout_s': (5.0, 's; an older temperature is stale', (0.1, 600.0), False),
    'state_timeout_s': (1.0, 's; an older relay state or decision is unknown', (0.05, 60.0),
                        False),
    'fix_timeout_s': (2.0, 's; positions are not interpolated across a longer fix gap',
                      (0.1, 60.0), False),
    'max_sample_gap_s': (0.5, 's; a longer gap between friction samples is flagged',
                         (0.01, 60.0), False),
}


def _seconds(stamp: TimeMsg) -> float:
    return Time.from_msg(stamp).nanoseconds * 1e-9


def _stamp(seconds: float) -> TimeMsg:
    return Time(nanoseconds=round(seconds * 1e9)).to_msg()


def default_record_file(now: datetime) -> Path:
    """~/.ros/treatment_record/shift_<UTC date>.gpkg: a restart the same day appends."""
    return Path.home() / '.ros' / 'treatment_record' / f'shift_{now:%Y-%m-%d}.gpkg'


class TreatmentLoggerNode(Node):
    """Writes the treatment record of the shift and publishes its totals."""

    def __init__(self) -> None:
        super().__init__('treatment_logger_node')
        try:
            self._declare_parameters()
        except ParameterException as error:
            raise ConfigurationError(f'bad parameter: {error}') from None

        config = SegmenterConfig(**{name: self.get_parameter(name).value
                                    for name in SEGMENTER_PARAMETERS})
        path = self.get_parameter('record_file').value or \
            str(default_record_file(datetime.now(UTC)))
        self._record = TreatmentRecord(path)  # RecordError propagates to main()
        self.shift = self._record.path.stem
        try:
            stored = list(self._record.segments())
        except RecordError:
            self._record.close()
            raise
        self._account = MaterialAccount().add_all(s.record for s in stored)
        odometer = stored[-1].record.start_distance_m + stored[-1].record.length_m \
            if stored else 0.0
        self._segmenter = Segmenter(config, start_distance_m=odometer)
        self._run = self._record.start_run(time.time(), {
            name: self.get_parameter(name).value for name in SEGMENTER_PARAMETERS})
        self._pending: list[SegmentRecord] = []   # finished, not yet written (write error)
        self._write_error = ''
        self._last: SegmentRecord | None = None
        self._fixes = 0
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._segment_pub = self.create_publisher(TreatmentSegment, 'treatment/segment',
                                                  SEGMENT_QOS)
        self._totals_pub = self.create_publisher(MaterialTotals, 'treatment/material',
                                                 TOTALS_QOS)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 INPUT_QOS)
        self.create_subscription(FrictionDecision, 'friction/decision', self._on_decision,
                                 DECISION_QOS)
        self.create_subscription(Temperature, 'roadwatch/pavement_temperature',
                                 self._on_pavement, qos_profile_sensor_data)
        self.create_subscription(Temperature, 'roadwatch/air_temperature', self._on_air,
                                 qos_profile_sensor_data)
        self.create_subscription(ApplicationCommand, 'applicator/command', self._on_command,
                                 INPUT_QOS)
        self.create_subscription(ApplicatorState, 'applicator/state', self._on_state,
                                 STATE_INPUT_QOS)
        self.create_subscription(NavSatFix, 'gnss/fix', self._on_fix, qos_profile_sensor_data)
        self.create_timer(self.get_parameter('report_period_s').value, self._report)
        self._publish_totals(None)
        self.get_logger().info(
            f'treatment record {self._record.path}: run {self._run}, '
            f'{self._account.segments} segments and {self._account.total_lb:.1f} lb so far')

    # --- parameters -------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        self.declare_parameter('record_file', '', ParameterDescriptor(
            description='shift GeoPackage, appended to if it exists; empty: '
                        '~/.ros/treatment_record/shift_<UTC date>.gpkg', read_only=True))
        for name, (default, description, bounds, runtime) in SEGMENTER_PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, read_only=not runtime,
                floating_point_range=[FloatingPointRange(from_value=bounds[0],
                                                         to_value=bounds[1])]))
        self.declare_parameter('report_period_s', 1.0, ParameterDescriptor(
            description='s between /diagnostics reports', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=60.0)]))

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changed = {p.name: p.value for p in params if p.name in SEGMENTER_PARAMETERS}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            config = replace(self._segmenter.config, **changed)
        except (ConfigurationError, TypeError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._segmenter.config = config
        return SetParametersResult(successful=True)

    # --- inputs -----------------------------------------------------------------------
    def _on_estimate(self, msg: FrictionEstimate) -> None:
        if not len(msg.speed) or not msg.sample_rate > 0.0 or \
                not len(msg.mu) == len(msg.valid) == len(msg.speed):
            self._segmenter.rejected_samples += max(len(msg.speed), 1)
            return
        self._finished(self._segmenter.add_samples(
            _seconds(msg.header.stamp), msg.sample_rate, msg.mu, msg.valid, msg.speed))

    def _on_decision(self, msg: FrictionDecision) -> None:
        try:
            decision = Decision(msg.decision)
        except ValueError:
            decision = Decision.UNKNOWN
        self._segmenter.decision.add(_seconds(msg.header.stamp), decision)

    def _on_pavement(self, msg: Temperature) -> None:
        self._segmenter.pavement.add(_seconds(msg.header.stamp), msg.temperature)

    def _on_air(self, msg: Temperature) -> None:
        self._segmenter.air.add(_seconds(msg.header.stamp), msg.temperature)

    def _on_command(self, msg: ApplicationCommand) -> None:
        self._segmenter.add_command(_seconds(msg.header.stamp), msg.apply, msg.material,
                                    msg.rate_lb_per_lane_mile)

    def _on_state(self, msg: ApplicatorState) -> None:
        known = msg.output != ApplicatorState.OUTPUT_UNKNOWN
        self._segmenter.relay.add(_seconds(msg.header.stamp),
                                  RelayReading(on=known and msg.applicator_on, known=known))

    def _on_fix(self, msg: NavSatFix) -> None:
        if msg.status.status >= NavSatStatus.STATUS_FIX:
            self._fixes += 1
            self._segmenter.fixes.add(_seconds(msg.header.stamp), msg.latitude, msg.longitude)

    # --- output -----------------------------------------------------------------------
    def _finished(self, records: list[SegmentRecord]) -> None:
        if not records:
            return
        self._pending.extend(records)
        written = 0
        try:
            for record in self._pending:
                fid = self._record.append(record, self._run)
                written += 1
                self._account.add(record)
                self._segment_pub.publish(self._segment_msg(record, fid))
            if self._write_error:
                self.get_logger().info(f'{self._record.path} is written again: {written} '
                                       'segments kept since the error are in it')
            self._write_error = ''
        except (sqlite3.Error, RecordError, OSError) as error:
            if not self._write_error:
                self.get_logger().error(
                    f'cannot write {self._record.path}: {error} ({_free(self._record.path)});'
                    ' keeping the segments to retry')
            self._write_error = str(error)
        self._last = self._pending[written - 1] if written else self._last
        del self._pending[:written]
        if written:
            self._publish_totals(self._last)

    def _segment_msg(self, r: SegmentRecord, fid: int) -> TreatmentSegment:
        msg = TreatmentSegment(
            segment_id=fid, shift=self.shift, start_time=_stamp(r.start_time),
            end_time=_stamp(r.end_time), start_distance=r.start_distance_m, length=r.length_m,
            speed=r.speed_mps, latitude=[p[0] for p in r.path],
            longitude=[p[1] for p in r.path], mu_mean=r.mu_mean, mu_min=r.mu_min,
            mu_valid_share=r.mu_valid_share, decision=int(r.decision),
            pavement_temperature=r.pavement_temp_c, air_temperature=r.air_temp_c,
            applicator_on=r.applicator_on, time_on=r.time_on_s, treated_length=r.treated_m,
            material=r.material, rate_lb_per_lane_mile=r.rate_lb_per_lane_mile,
            material_placed=r.material_lb, flags=int(r.flags))
        msg.header.stamp = _stamp(r.end_time)
        return msg

    def _publish_totals(self, last: SegmentRecord | None) -> None:
        a = self._account
        materials = sorted(a.pounds)
        msg = MaterialTotals(
            shift=self.shift, segments=a.segments, distance=a.distance_m,
            treated_length=a.treated_m, time_on=a.time_on_s, total_placed=a.total_lb,
            materials=materials, placed=[a.pounds[m] for m in materials])
        msg.header.stamp = _stamp(last.end_time) if last else self.get_clock().now().to_msg()
        self._totals_pub.publish(msg)

    def _report(self) -> None:
        a, last = self._account, self._last
        flags = last.flags if last else Flag(0)
        if self._write_error:
            level, message = ERROR, f'cannot write the record: {self._write_error}'
        elif last is None:
            level, message = OK, 'waiting for friction samples'
        elif flags & (Flag.NO_FIX | Flag.RELAY_UNKNOWN | Flag.RATE_UNKNOWN):
            names = ', '.join(f.name.lower() for f in Flag if f & flags)
            level, message = WARN, f'recording, last segment flagged: {names}'
        else:
            level, message = OK, 'recording'
        values = {
            'record_file': str(self._record.path), 'run': self._run,
            'segments': a.segments, 'distance_km': f'{a.distance_m / 1000.0:.3f}',
            'lane_miles_treated': f'{a.lane_miles_treated:.3f}',
            'total_lb': f'{a.total_lb:.1f}',
            **{f'lb_{material}': f'{pounds:.1f}' for material, pounds in sorted(a.pounds.items())},
            'last_segment_flags': int(flags), 'pending_segments': len(self._pending),
            'fixes_received': self._fixes,
            'rejected_samples': self._segmenter.rejected_samples,
        }
        self._diagnostics.publish(self._diagnostics.status(
            'treatment record', level, message, 'treatment_logger', values))

    def close_record(self) -> None:
        """Write the open segment and close the file (SIGINT, SIGTERM)."""
        last = self._segmenter.flush()
        if last is not None:
            self._finished([last])
        self._record.close()


def _free(path: Path) -> str:
    """The room left on the file's disk, for the error line."""
    try:
        return f'{shutil.disk_usage(path.parent).free / 1e6:.0f} MB free on its disk'
    except OSError as error:
        return f'free space unknown: {error}'


def main(args: list[str] | None = None) -> None:
    run_node(TreatmentLoggerNode, 'treatment_logger_node', (ApplicatorControlError,), args,
             spin=spin_until_signal(executor=EventsExecutor),
             cleanup=TreatmentLoggerNode.close_record)


if __name__ == '__main__':
    main()

"""Slip angle and friction from the in-tire piezo sensor, per contact patch (report ch. 7-8).

A thin ROS shell around the offline library. Live input: PiezoVoltage batches on
`input_topic` go into voltage_stream.StreamAnalyzer (rolling `buffer_s` window, sequence
gaps restart it) and every contact patch is published once on `piezo/slip_angle`. Bag
input (`input_bag`): the bag's trace is analysed once with analyze_trace at start-up and
its results are published, one every 10 ms, as soon as `piezo/slip_angle` has a
subscriber; the node then keeps running. Without `reference_csv` there is no f(x)
(section 7.3.1): the node warns, analyses nothing and reports ERROR in /diagnostics.
"""

from collections import Counter, deque
import math
from typing import Any

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time

from friction_msgs.msg import PiezoVoltage, SlipAngleEstimate
from piezo_analysis.errors import ConfigurationError, PiezoAnalysisError, TraceFormatError
from piezo_analysis.friction_estimation import SlipMap
from piezo_analysis.patch_analysis import (
    REPORT_SPEED_M_S,
    AnalysisParams,
    PatchResult,
    PatchStatus,
    SignalParams,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.trace_bag import DEFAULT_TOPIC, read_trace, read_trace_bag
from piezo_analysis.vertical_load import pound_force_to_newtons, wheel_vertical_force_n
from piezo_analysis.voltage_stream import StreamAnalyzer, VoltageBatch
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

RESULT_TOPIC = 'piezo/slip_angle'
BAG_PUBLISH_PERIOD_S = 0.01

_STATUS = {
    PatchStatus.OK: SlipAngleEstimate.STATUS_OK,
    PatchStatus.NO_CONTACT_PATCH: SlipAngleEstimate.STATUS_NO_CONTACT_PATCH,
    PatchStatus.FIT_FAILED: SlipAngleEstimate.STATUS_FIT_FAILED,
}

# name, default, description, (min, max) or None; all read-only (applied at start-up).
PARAMETERS: tuple[tuple[str, Any, str, tuple[float, float] | None], ...] = (
    ('reference_csv', '', 'zero-slip reference trace (time_s/voltage_v CSV, or a bag) of '
     'the same setup, for f(x) (section 7.3.1); required, empty = analyse nothing', None),
    ('input_bag', '', "'' = analyse input_topic live; else a rosbag2 directory or "
     '.mcap/.db3 file whose input_topic is analysed once', None),
    ('input_topic', DEFAULT_TOPIC, 'friction_msgs/msg/PiezoVoltage topic (also in input_bag)',
     None),
    ('frame_id', 'piezo_sensor', 'header.frame_id of the published estimates', None),
    ('buffer_s', 4.0, 's of samples kept and analysed; must exceed the longest patch '
     '(2 s) + analysis_interval_s', (0.1, 600.0)),
    ('analysis_interval_s', 0.5, 's of new samples between two analyses of the buffer',
     (0.01, 60.0)),
    ('diagnostics_period_s', 1.0, 's between /diagnostics reports', (0.01, 60.0)),
    ('speed_m_s', REPORT_SPEED_M_S, 'ground speed, x = v (t - t_1) (chapter 8)',
     (1e-3, 100.0)),
    ('c0_f', PiezoCircuit.c0_f, 'piezo film capacitance C_0 [F] (section 7.1)', (1e-15, 1.0)),
    ('ce_f', PiezoCircuit.ce_f, 'external capacitance C_E [F] (section 7.1)', (0.0, 1.0)),
    ('rl_ohm', PiezoCircuit.rl_ohm, 'load resistance R_L [ohm] (section 7.1)', (1.0, 1e15)),
    ('slip_a', SlipMap.a_deg_per_v_per_m, 'slip map slope a [deg per V/m]: '
     'slip = a |alpha| - b (section 8.1)', None),
    ('slip_b', SlipMap.b_deg, 'slip map offset b [deg] (section 8.1)', None),
    ('bk_n_per_m2', 0.0, 'bk of eq. 5.24 [N/m^2]; 0 = not calibrated, mu is not estimated',
     (0.0, 1e12)),
    ('fz_n', 0.0, 'vertical force on the wheel F_z [N]; 0 = from weight_lb (eq. 6.1)',
     (0.0, 1e6)),
    ('weight_lb', 100.0, 'weight on the link [lb], gives F_z by eq. 6.1 when fz_n = 0',
     (0.0, 1e5)),
)


def _descriptor(description: str, bounds: tuple[float, float] | None) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(description=description, read_only=True)
    if bounds is not None:
        descriptor.floating_point_range = [
            FloatingPointRange(from_value=bounds[0], to_value=bounds[1])]
    return descriptor


def to_slip_angle_estimate(result: PatchResult, frame_id: str) -> SlipAngleEstimate:
    """SlipAngleEstimate of one PatchResult; stamp = patch entry t_1, 0 if not determined."""
    msg = SlipAngleEstimate(
        slip_angle=result.slip_angle_rad, alpha=result.alpha_v_per_m, beta=result.beta,
        contact_patch_length=result.contact_length_m, sliding_start=result.sliding_start_m,
        mu=result.mu, whole_patch_sliding=bool(result.whole_patch_sliding),
        fit_residual=result.fit_residual_v, status=_STATUS[result.status],
        message=result.message)
    if math.isfinite(result.start_s):
        msg.header.stamp = Time(nanoseconds=round(result.start_s * 1e9)).to_msg()
    msg.header.frame_id = frame_id
    return msg


class SlipAngleNode(Node):
    """Publishes a SlipAngleEstimate per contact patch of the piezo voltage stream."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('slip_angle_node', **kwargs)
        try:
            for name, default, description, bounds in PARAMETERS:
                self.declare_parameter(name, default, _descriptor(description, bounds))
        except ParameterException as error:
            raise ConfigurationError(f'bad parameter: {error}') from None
        self._frame_id: str = self._value('frame_id')
        self._counts: Counter[PatchStatus] = Counter()
        self._stream: StreamAnalyzer | None = None
        self._bag_results: deque[PatchResult] = deque()
        self._rejected_batches = 0
        self._batches = 0
        self._batches_at_report = 0
        self._gaps_at_report = 0
        self._publisher = self.create_publisher(
            SlipAngleEstimate, RESULT_TOPIC,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_timer(self._value('diagnostics_period_s'), self._report)

        params = self._analysis_params()
        self._idle = params is None
        topic = self.resolve_topic_name(self._value('input_topic'))
        bag = self._value('input_bag')
        if params is None:
            self._source = 'none (no reference_csv)'
            self.get_logger().warning(
                'no reference_csv configured: without the zero-slip profile f(x) nothing is '
                'analysed; set reference_csv to a zero-slip trace of this setup')
        elif bag:
            self._source = f'bag {bag} {topic}'
            self._start_bag(bag, topic, params)
        else:
            self._source = f'topic {topic}'
            self._stream = StreamAnalyzer(params, self._value('buffer_s'),
                                          self._value('analysis_interval_s'))
            self.create_subscription(PiezoVoltage, topic, self._on_voltage,
                                     qos_profile_sensor_data)
            self.get_logger().info(f'analysing {topic}, publishing on '
                                   f'{self.resolve_topic_name(RESULT_TOPIC)}')

    @property
    def stream(self) -> StreamAnalyzer | None:
        """The live analysis (None with bag input or without a reference)."""
        return self._stream

    def _value(self, name: str) -> Any:
        return self.get_parameter(name).value

    def _analysis_params(self) -> AnalysisParams | None:
        """AnalysisParams from the parameters; None without reference_csv."""
        signal = SignalParams(speed_m_s=self._value('speed_m_s'), circuit=PiezoCircuit(
            c0_f=self._value('c0_f'), ce_f=self._value('ce_f'), rl_ohm=self._value('rl_ohm')))
        reference = self._value('reference_csv')
        if not reference:
            return None
        try:
            zero_slip = fit_reference_profile(*read_trace(reference), signal)
        except (OSError, PiezoAnalysisError) as error:
            raise ConfigurationError(f'reference_csv {reference}: {error}') from None
        fz_n = self._value('fz_n') or wheel_vertical_force_n(
            pound_force_to_newtons(self._value('weight_lb')))
        return AnalysisParams(
            zero_slip=zero_slip, fz_n=fz_n, signal=signal,
            slip_map=SlipMap(self._value('slip_a'), self._value('slip_b')),
            bk_n_per_m2=self._value('bk_n_per_m2') or None)

    def _start_bag(self, bag: str, topic: str, params: AnalysisParams) -> None:
        try:
            time_s, voltage_v = read_trace_bag(bag, topic)
        except (OSError, PiezoAnalysisError) as error:
            raise ConfigurationError(f'input_bag {bag}: {error}') from None
        self._bag_results.extend(analyze_trace(time_s, voltage_v, params))
        self.get_logger().info(
            f'{bag}: {len(self._bag_results)} results from {time_s.size} samples of {topic}; '
            f'publishing them once {RESULT_TOPIC} has a subscriber')
        self._bag_timer = self.create_timer(BAG_PUBLISH_PERIOD_S, self._publish_bag_result)

    def _publish_bag_result(self) -> None:
        if self._publisher.get_subscription_count() == 0:
            return
        self._publish(self._bag_results.popleft())
        if not self._bag_results:
            self._bag_timer.cancel()
            self.get_logger().info('all results of the bag published')

    def _on_voltage(self, msg: PiezoVoltage) -> None:
        try:
            batch = VoltageBatch(
                stamp_ns=msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec,
                first_sequence=msg.first_sequence, sample_rate_hz=msg.sample_rate,
                voltage_v=np.asarray(msg.voltage, dtype=float))
        except TraceFormatError as error:
            self._rejected_batches += 1
            self.get_logger().warning(f'batch {msg.first_sequence} rejected: {error}',
                                      throttle_duration_sec=5.0)
            return
        self._batches += 1
        gaps = self._stream.gaps
        results = self._stream.add_batch(batch)
        if self._stream.gaps != gaps:
            self.get_logger().warning(
                f'batch {msg.first_sequence} does not continue the stream (sequence gap or '
                'stamp going back): buffer restarted', throttle_duration_sec=5.0)
        for result in results:
            self._publish(result)

    def _publish(self, result: PatchResult) -> None:
        self._counts[result.status] += 1
        self._publisher.publish(to_slip_angle_estimate(result, self._frame_id))

    def _report(self) -> None:
        stream = self._stream
        gaps = stream.gaps if stream is not None else 0
        if self._idle:
            level, message = ERROR, 'no reference profile: nothing analysed'
        elif stream is not None and self._batches == self._batches_at_report:
            level, message = WARN, 'no voltage batches received'
        elif gaps != self._gaps_at_report:
            level, message = WARN, 'sequence gaps: buffer restarted'
        else:
            level, message = OK, 'analysing'
        self._batches_at_report, self._gaps_at_report = self._batches, gaps
        values = {
            'source': self._source,
            'patches_ok': self._counts[PatchStatus.OK],
            'no_contact_patch': self._counts[PatchStatus.NO_CONTACT_PATCH],
            'fit_failed': self._counts[PatchStatus.FIT_FAILED],
            'gaps': gaps,
            'batches': self._batches,
            'rejected_batches': self._rejected_batches,
            'samples': stream.samples if stream is not None else 0,
            'buffer_length_s': f'{stream.duration_s:.3f}' if stream is not None else '0.000',
            'bag_results_pending': len(self._bag_results),
        }
        self._diagnostics.publish(self._diagnostics.status(
            'piezo slip angle', level, message, self._frame_id, values))


def main(args: list[str] | None = None) -> None:
    run_node(SlipAngleNode, 'slip_angle_node', (PiezoAnalysisError,), args)


if __name__ == '__main__':
    main()

"""Change detector node (report §1.4.5): road-surface changes and the low-friction call.

Subscribes to `friction/estimate`, runs the likelihood-ratio test of eq. 1.12–1.13 (or
the configured variant) on the filtered μ = filtered_force / normal_force (eq. 1.1) in
`DetectionStage`, and publishes:

* `friction/decision` (FrictionDecision): the decision as stamped state, every
  `decision_period_s`, at start-up, on each change and after a restart; *unknown* until
  `settle_s` of valid estimates have arrived since the node started, its parameters
  changed or its input stream restarted, so a consumer never acts on a stale or
  inherited decision;
* `friction/surface_event` (SurfaceChangeEvent): each change of the decision, with the
  sample from which it holds and the estimated sample where the wheel crossed it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time

from friction_msgs.msg import FrictionDecision, FrictionEstimate, SurfaceChangeEvent
from friction_sensing.decision_state import DecisionTracker
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode
from friction_sensing.pipeline import DetectionStage
from snowplow_runtime.node_main import run_node

ESTIMATE_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
DECISION_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
DECISION_PARAMETERS = {
    'decision_period_s': (0.1, ParameterDescriptor(
        description='s between friction/decision messages', read_only=True,
        floating_point_range=[FloatingPointRange(from_value=0.01, to_value=0.5)])),
    'settle_s': (1.0, ParameterDescriptor(
        description='s of valid estimates before a (re)started stream is decided on',
        read_only=True,
        floating_point_range=[FloatingPointRange(from_value=0.0, to_value=10.0)])),
}
METHODS = {'lrt': SurfaceChangeEvent.METHOD_LIKELIHOOD_RATIO,
           'cusum': SurfaceChangeEvent.METHOD_CUSUM,
           'weighted_cusum': SurfaceChangeEvent.METHOD_CUSUM}


class ChangeDetectorNode(PipelineStageNode):
    """friction/estimate -> friction/decision and friction/surface_event."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('change_detector_node', DetectionStage, DECISION_PARAMETERS, **kwargs)
        self._tracker = DecisionTracker(
            round(self.get_parameter('settle_s').value * self.config.sample_rate_hz))
        self._batch: tuple[int, int, float] | None = None  # stamp ns, first sequence, rate
        self._pub = self.create_publisher(SurfaceChangeEvent, 'friction/surface_event',
                                          EVENT_QOS)
        self._decision_pub = self.create_publisher(FrictionDecision, 'friction/decision',
                                                   DECISION_QOS)
        estimate_qos = self.stream_qos if self.get_parameter('reliable').value \
            else ESTIMATE_QOS
        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 estimate_qos)
        self._processed = 0  # samples the stage has seen: its event indices count from 0
        self.create_timer(self.get_parameter('decision_period_s').value,
                          self._publish_decision)
        self._publish_decision()

    def on_stage_restart(self, reason: str) -> None:
        self._processed = 0
        self._tracker.restart(reason)
        self._publish_decision()

    def _on_estimate(self, msg: FrictionEstimate) -> None:
        count = len(msg.mu)
        valid = np.asarray(msg.valid, bool)
        self.track(msg.first_sequence, count, int(np.count_nonzero(~valid)), msg.header.stamp)
        speed = np.asarray(msg.speed) if len(msg.speed) == count else None
        if speed is None:
            self.get_logger().warning(
                f'friction/estimate has {len(msg.speed)} speed values for {count} samples '
                '(a filter_node or bag from before the speed field?): the entering '
                'threshold is not speed-scheduled for it', throttle_duration_sec=10.0)
        mu = np.asarray(msg.filtered_force) / msg.normal_force
        detection = self.timed(lambda: self.stage.process(
            mu, valid, np.asarray(msg.mu_stddev), speed))
        # stage index -> sequence number, through this batch (the input has no gaps
        # inside a batch; a change found across a gap is placed as if there was none)
        offset = msg.first_sequence - self._processed
        self._processed += count
        batch_start = Time.from_msg(msg.header.stamp).nanoseconds
        self._batch = (batch_start, msg.first_sequence, msg.sample_rate)
        changes = []
        for event in detection.events:
            out = SurfaceChangeEvent(
                sequence=event.index + offset, change_sequence=max(0, event.change_index
                                                                    + offset),
                mu_before=event.mu_before, mu_after=event.mu_after,
                test_statistic=event.statistic, threshold=event.threshold,
                method=METHODS.get(event.method, SurfaceChangeEvent.METHOD_LIKELIHOOD_RATIO),
                low_friction=bool(event.low_friction))
            out.header.frame_id = msg.header.frame_id
            out.header.stamp = self.stamp(*self._batch, out.sequence)
            out.change_stamp = self.stamp(*self._batch, out.change_sequence)
            changes.append(out.change_sequence)
            self._pub.publish(out)
            self.get_logger().info(
                f'{"low" if out.low_friction else "high"} friction from sample {out.sequence}'
                f': mu {out.mu_before:.2f} -> {out.mu_after:.2f}, '
                f'statistic {out.test_statistic:.1f} > {out.threshold:.1f}')
        if self._tracker.update(msg.first_sequence, detection.low_friction, valid, mu,
                                changes):
            self._publish_decision()

    def _publish_decision(self) -> None:
        """The current decision, stamped with the newest sample decided on (before the
        first estimate: now)."""
        state = self._tracker.snapshot
        rule = self.config.detector
        out = FrictionDecision(decision=state.decision.value, reason=state.reason,
                               mu_level=state.mu_level, mu_on_below=rule.mu_on_below,
                               mu_off_at=rule.mu_off_at)
        if self._batch is None or state.sequence is None:
            out.header.stamp = self.get_clock().now().to_msg()
        else:
            out.sequence = state.sequence
            out.header.stamp = self.stamp(*self._batch, state.sequence)
            if state.change_sequence is not None:
                out.change_stamp = self.stamp(*self._batch, state.change_sequence)
        self._decision_pub.publish(out)

    @staticmethod
    def stamp(batch_start_ns: int, first_sequence: int, rate_hz: float, sequence: int):
        """Acquisition time of `sequence` from the batch's stamp; a change placed before a
        clock's zero (sim time starting at 0) is stamped 0 instead of failing."""
        offset_s = (sequence - first_sequence) / rate_hz
        return Time(nanoseconds=max(0, batch_start_ns + round(offset_s * 1e9))).to_msg()


def main(args: list[str] | None = None) -> None:
    run_node(ChangeDetectorNode, 'change_detector_node', (ConfigError,), args)


if __name__ == '__main__':
    main()

"""Change detector node (report §1.4.5): road-surface changes and the low-friction call.

Subscribes to `friction/estimate`, runs the likelihood-ratio test of eq. 1.12–1.13 (or
the configured variant) on the filtered μ = filtered_force / normal_force (eq. 1.1; the
message's `mu` is its smoothed, published form; its `speed` schedules the weighted CUSUM's
entering threshold) in `DetectionStage`, and publishes a
`SurfaceChangeEvent` on `friction/surface_event` for every change of the decision, with
the sample from which it holds and the estimated sample where the wheel crossed the
change. Events are reliable and transient-local, so a late subscriber still gets the
current decision.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time

from friction_msgs.msg import FrictionEstimate, SurfaceChangeEvent
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode
from friction_sensing.pipeline import DetectionStage
from snowplow_runtime.node_main import run_node

ESTIMATE_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
EVENT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
METHODS = {'lrt': SurfaceChangeEvent.METHOD_LIKELIHOOD_RATIO,
           'cusum': SurfaceChangeEvent.METHOD_CUSUM,
           'weighted_cusum': SurfaceChangeEvent.METHOD_CUSUM}


class ChangeDetectorNode(PipelineStageNode):
    """friction/estimate -> friction/surface_event."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('change_detector_node', DetectionStage, **kwargs)
        self._pub = self.create_publisher(SurfaceChangeEvent, 'friction/surface_event',
                                          EVENT_QOS)
        estimate_qos = self.stream_qos if self.get_parameter('reliable').value \
            else ESTIMATE_QOS
        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 estimate_qos)
        self._processed = 0  # samples the stage has seen: its event indices count from 0

    def _on_estimate(self, msg: FrictionEstimate) -> None:
        count = len(msg.mu)
        valid = np.asarray(msg.valid, bool)
        self.track(msg.first_sequence, count, int(np.count_nonzero(~valid)))
        speed = np.asarray(msg.speed) if len(msg.speed) == count else None
        if speed is None:
            self.get_logger().warning(
                f'friction/estimate has {len(msg.speed)} speed values for {count} samples '
                '(a filter_node or bag from before the speed field?): the entering '
                'threshold is not speed-scheduled for it', throttle_duration_sec=10.0)
        detection = self.timed(lambda: self.stage.process(
            np.asarray(msg.filtered_force) / msg.normal_force, valid,
            np.asarray(msg.mu_stddev), speed))
        # stage index -> sequence number, through this batch (the input has no gaps
        # inside a batch; a change found across a gap is placed as if there was none)
        offset = msg.first_sequence - self._processed
        self._processed += count
        batch_start = Time.from_msg(msg.header.stamp).nanoseconds
        for event in detection.events:
            out = SurfaceChangeEvent(
                sequence=event.index + offset, change_sequence=max(0, event.change_index
                                                                    + offset),
                mu_before=event.mu_before, mu_after=event.mu_after,
                test_statistic=event.statistic, threshold=event.threshold,
                method=METHODS.get(event.method, SurfaceChangeEvent.METHOD_LIKELIHOOD_RATIO),
                low_friction=bool(event.low_friction))
            out.header.frame_id = msg.header.frame_id
            out.header.stamp = self.stamp(batch_start, out.sequence, msg)
            out.change_stamp = self.stamp(batch_start, out.change_sequence, msg)
            self._pub.publish(out)
            self.get_logger().info(
                f'{"low" if out.low_friction else "high"} friction from sample {out.sequence}'
                f': mu {out.mu_before:.2f} -> {out.mu_after:.2f}, '
                f'statistic {out.test_statistic:.1f} > {out.threshold:.1f}')

    @staticmethod
    def stamp(batch_start_ns: int, sequence: int, msg: FrictionEstimate):
        """Acquisition time of `sequence` from the batch's stamp; a change placed before a
        clock's zero (sim time starting at 0) is stamped 0 instead of failing."""
        offset_s = (sequence - msg.first_sequence) / msg.sample_rate
        return Time(nanoseconds=max(0, batch_start_ns + round(offset_s * 1e9))).to_msg()


def main(args: list[str] | None = None) -> None:
    run_node(ChangeDetectorNode, 'change_detector_node', (ConfigError,), args)


if __name__ == '__main__':
    main()

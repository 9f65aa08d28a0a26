"""Friction filter node (report §1.4): lateral force -> μ per sample.

Subscribes to `friction_wheel/compensated`, runs the configured force filter (biased
QMF of eq. 1.4–1.7, accelerometer-aided of eq. 1.8–1.10, Hann mean or the Butterworth
baseline) and μ = F_lat / F_N (eq. 1.1) in `EstimationStage`, and publishes one
`FrictionEstimate` per batch on `friction/estimate` with a value for every sample.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy

from friction_msgs.msg import FrictionEstimate, WheelSamples
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode, unusable_count
from friction_sensing.pipeline import EstimationStage
from snowplow_runtime.node_main import run_node

FILTER_TYPES = {
    'butterworth': FrictionEstimate.FILTER_BUTTERWORTH,
    'hann_mean': FrictionEstimate.FILTER_HANN_MEAN,
    'biased_qmf': FrictionEstimate.FILTER_BIASED_QMF,
    'accel_aided': FrictionEstimate.FILTER_ACCEL_AIDED,
    'fused': FrictionEstimate.FILTER_FUSED,
}

ESTIMATE_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)


class FilterNode(PipelineStageNode):
    """friction_wheel/compensated -> friction/estimate."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('filter_node', EstimationStage, **kwargs)
        estimate_qos = self.stream_qos if self.get_parameter('reliable').value \
            else ESTIMATE_QOS
        self._pub = self.create_publisher(FrictionEstimate, 'friction/estimate', estimate_qos)
        self.create_subscription(WheelSamples, 'friction_wheel/compensated', self._on_samples,
                                 self.stream_qos)

    def _on_samples(self, msg: WheelSamples) -> None:
        flags = np.asarray(msg.flags, np.uint8)
        self.track(msg.first_sequence, len(msg.lateral_force), unusable_count(flags),
                   msg.header.stamp)
        estimate = self.timed(lambda: self.stage.process(
            np.asarray(msg.lateral_force), np.asarray(msg.vertical_acceleration),
            np.asarray(msg.speed), flags))
        out = FrictionEstimate(
            header=msg.header, first_sequence=msg.first_sequence, sample_rate=msg.sample_rate,
            mu=estimate.mu, mu_stddev=estimate.mu_sigma,
            filtered_force=estimate.filtered_force_n, valid=estimate.valid.tolist(),
            speed=estimate.speed_mps,
            normal_force=self.config.friction.normal_force_n,
            filter_type=FILTER_TYPES[self.config.filter.filter_type])
        self._pub.publish(out)


def main(args: list[str] | None = None) -> None:
    run_node(FilterNode, 'filter_node', (ConfigError,), args)


if __name__ == '__main__':
    main()

"""Steering compensation node (report §2.2): removes the steering part of the force.

Subscribes to raw `friction_wheel/samples`, subtracts the scaled, delayed, low-passed
lateral demand from the lateral force (`SteeringStage`) and republishes the batch on
`friction_wheel/compensated`, with FLAG_UNCOMPENSATED where the correction could not be
applied. Every other field is passed on unchanged. The demand is the lateral
acceleration or, with `curvature_source: yaw_rate`, r * v from the yaw rate of
`sensor_msgs/Imu` on `vehicle/imu` (angular_velocity.z; remap it to any IMU driver's
topic), where that is at most `yaw_rate_max_age_s` old (`YawRateTrack`); once a yaw rate
is configured, the source in use in the latest batch and the share of the samples since
the last report that took the yaw rate are reported on /diagnostics.
"""

from __future__ import annotations

import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from sensor_msgs.msg import Imu

from friction_msgs.msg import WheelSamples
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode, unusable_count
from friction_sensing.pipeline import SteeringStage
from friction_sensing.steering_config import CURVATURE_SOURCES, MAX_YAW_RATE_AGE_S
from friction_sensing.yaw_rate_track import YawRateTrack
from snowplow_runtime.diagnostics import OK, WARN
from snowplow_runtime.node_main import run_node

YAW_RATE_TOPIC = 'vehicle/imu'
DESCRIPTORS = {
    'curvature_source': ParameterDescriptor(
        description='lateral demand of the steering compensation: lateral_accel (the '
                    'accelerometer) or yaw_rate (r * v from sensor_msgs/Imu on '
                    f'{YAW_RATE_TOPIC}, the accelerometer where r is stale)',
        additional_constraints=' | '.join(CURVATURE_SOURCES)),
    'yaw_rate_max_age_s': ParameterDescriptor(
        description='s: a yaw rate older than this at a sample is not used',
        floating_point_range=[FloatingPointRange(from_value=0.001,
                                                 to_value=MAX_YAW_RATE_AGE_S)]),
}


class SteeringCompensationNode(PipelineStageNode):
    """friction_wheel/samples (+ vehicle/imu) -> friction_wheel/compensated."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('steering_compensation_node', SteeringStage,
                         descriptors=DESCRIPTORS, **kwargs)
        self._yaw = YawRateTrack(self.config.steering.yaw_rate_max_age_s)
        self._yaw_messages = 0
        self._yaw_unusable = 0
        self._period = [0, 0]   # samples, of which from the yaw rate, since the last report
        self._last_batch = (0, 0)  # the same for the latest batch
        self._age_s = math.nan  # age of the newest yaw rate at the end of the last batch
        self._imu_subscription = None
        self._pub = self.create_publisher(WheelSamples, 'friction_wheel/compensated',
                                          self.stream_qos)
        self.create_subscription(WheelSamples, 'friction_wheel/samples', self._on_samples,
                                 self.stream_qos)
        self._subscribe_yaw_rate()

    def _wants_yaw_rate(self) -> bool:
        steering = self.config.steering
        return steering.enabled and steering.curvature_source == 'yaw_rate'

    def _subscribe_yaw_rate(self) -> None:
        if self._imu_subscription is None and self._wants_yaw_rate():
            self._imu_subscription = self.create_subscription(
                Imu, YAW_RATE_TOPIC, self._on_imu, self.stream_qos)

    def on_stage_restart(self, reason: str) -> None:
        self._yaw.max_age_s = self.config.steering.yaw_rate_max_age_s
        self._subscribe_yaw_rate()

    def _on_imu(self, msg: Imu) -> None:
        """angular_velocity.z [rad/s, positive left]; covariance[0] = -1: not given."""
        rate = msg.angular_velocity.z
        if msg.angular_velocity_covariance[0] == -1.0 or not math.isfinite(rate):
            rate = math.nan
            self._yaw_unusable += 1
        self._yaw_messages += 1
        self._yaw.add(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, rate)

    def _on_samples(self, msg: WheelSamples) -> None:
        flags_in = np.asarray(msg.flags, np.uint8)
        count = len(msg.lateral_force)
        self.track(msg.first_sequence, count, unusable_count(flags_in), msg.header.stamp)
        yaw = None
        if self._wants_yaw_rate():
            start = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            times = start + np.arange(count) / msg.sample_rate
            yaw = self._yaw.sample(times).yaw_rate_radps
            newest = self._yaw.newest_stamp_s
            self._age_s = math.nan if newest is None or not count else times[-1] - newest
        used = self.stage.yaw_samples
        force, flags = self.timed(lambda: self.stage.process(
            np.asarray(msg.lateral_force), np.asarray(msg.lateral_acceleration),
            np.asarray(msg.vertical_acceleration), np.asarray(msg.speed), flags_in, yaw))
        self._last_batch = (count, max(0, self.stage.yaw_samples - used))
        self._period[0] += count
        self._period[1] += self._last_batch[1]
        msg.lateral_force = force
        msg.flags = np.asarray(flags, np.uint8).tobytes()
        self._pub.publish(msg)

    def extra_statuses(self) -> list[DiagnosticStatus]:
        """The curvature source, once a yaw rate was configured (module docstring)."""
        samples, from_yaw = self._period
        self._period = [0, 0]
        if self._imu_subscription is None:
            return []
        share = from_yaw / samples if samples else 0.0
        configured = self.config.steering.curvature_source if self.config.steering.enabled \
            else 'none (steering.enabled false)'
        last_count, last_from_yaw = self._last_batch
        if not self._wants_yaw_rate():
            level, message = OK, 'lateral accelerometer (configured)'
        elif not last_count:
            level, message = WARN, 'no samples yet'
        elif last_from_yaw == last_count:
            level, message = OK, 'yaw rate'
        elif last_from_yaw:
            level, message = WARN, 'yaw rate, lateral accelerometer where it was stale'
        else:
            level, message = WARN, 'lateral accelerometer: yaw rate stale or missing'
        values = {
            'configured_source': configured,
            'share_from_yaw_rate': f'{share:.3f}',
            'yaw_rate_age_s': f'{self._age_s:.3f}',
            'yaw_rate_max_age_s': self._yaw.max_age_s,
            'yaw_rate_messages': self._yaw_messages,
            'yaw_rate_not_usable': self._yaw_unusable,
            'yaw_rate_restarts': self._yaw.restarts,
        }
        return [self.diagnostics.status('curvature source', level, message, YAW_RATE_TOPIC,
                                        values)]


def main(args: list[str] | None = None) -> None:
    run_node(SteeringCompensationNode, 'steering_compensation_node', (ConfigError,), args)


if __name__ == '__main__':
    main()

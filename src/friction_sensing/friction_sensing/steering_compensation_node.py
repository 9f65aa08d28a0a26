"""Steering compensation node (report §2.2): removes the steering part of the force.

Subscribes to raw `friction_wheel/samples`, subtracts the scaled, delayed, low-passed
lateral demand from the lateral force (`SteeringStage`) and republishes the batch on
`friction_wheel/compensated`, with FLAG_UNCOMPENSATED where the correction could not be
applied. Every other field is passed on unchanged. The demand is the lateral
acceleration or, with `curvature_source: yaw_rate`, r * v from the yaw rate of
`sensor_msgs/Imu` on `vehicle/imu` (angular_velocity.z; remap it to any IMU driver's
topic), with `steering_angle`, kappa * v^2 from `friction_msgs/SteeringWheelAngle` on
`vehicle/steering_wheel_angle` (status OK only), where that signal is at most its
`*_max_age_s` old (`SignalTrack`); once such a source is configured, the source in use in
the latest batch and the share of the samples since the last report that took it are
reported on /diagnostics.
"""

from __future__ import annotations

import math
from typing import Any

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from sensor_msgs.msg import Imu

from friction_msgs.msg import SteeringWheelAngle, WheelSamples
from friction_sensing.errors import ConfigError
from friction_sensing.node_support import PipelineStageNode, unusable_count
from friction_sensing.pipeline import SteeringStage
from friction_sensing.signal_track import SignalTrack
from friction_sensing.steering_config import (
    CURVATURE_SOURCES,
    KINEMATIC_RANGES,
    MAX_SIGNAL_AGE_S,
)
from snowplow_runtime.diagnostics import OK, WARN
from snowplow_runtime.node_main import run_node

TOPICS = {'yaw_rate': 'vehicle/imu', 'steering_angle': 'vehicle/steering_wheel_angle'}
"""Topic of each curvature source other than the accelerometer."""
LABELS = {'yaw_rate': 'yaw rate', 'steering_angle': 'steering angle'}
_AGE_RANGE = [FloatingPointRange(from_value=0.001, to_value=MAX_SIGNAL_AGE_S)]
DESCRIPTORS = {
    'curvature_source': ParameterDescriptor(
        description='lateral demand of the steering compensation: lateral_accel (the '
                    'accelerometer), yaw_rate (r * v from sensor_msgs/Imu on '
                    f'{TOPICS["yaw_rate"]}) or steering_angle (kappa * v^2 from '
                    f'friction_msgs/SteeringWheelAngle on {TOPICS["steering_angle"]}); the '
                    'accelerometer where that signal is stale',
        additional_constraints=' | '.join(CURVATURE_SOURCES)),
    'yaw_rate_max_age_s': ParameterDescriptor(
        description='s: a yaw rate older than this at a sample is not used',
        floating_point_range=_AGE_RANGE),
    'steering_angle_max_age_s': ParameterDescriptor(
        description='s: a steering wheel angle older than this at a sample is not used',
        floating_point_range=_AGE_RANGE),
    **{name: ParameterDescriptor(description=description, floating_point_range=[
        FloatingPointRange(from_value=KINEMATIC_RANGES[name][0],
                           to_value=KINEMATIC_RANGES[name][1])])
       for name, description in (
           ('steering_ratio', 'steering wheel to road wheel angle ratio (kinematic model)'),
           ('wheelbase_m', 'm: wheelbase of the kinematic bicycle model'),
           ('steering_angle_offset_rad', 'rad: steering wheel angle reading when straight'))},
}


class SteeringCompensationNode(PipelineStageNode):
    """friction_wheel/samples (+ vehicle/imu or vehicle/steering_wheel_angle) ->
    friction_wheel/compensated."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('steering_compensation_node', SteeringStage,
                         descriptors=DESCRIPTORS, **kwargs)
        self._tracks = {source: SignalTrack(self._max_age_s(source)) for source in TOPICS}
        self._messages = dict.fromkeys(TOPICS, 0)
        self._unusable = dict.fromkeys(TOPICS, 0)
        self._period = [0, 0]   # samples, of which from the source, since the last report
        self._last_batch = (0, 0)  # the same for the latest batch
        self._age_s = math.nan  # age of the source's newest value at the end of the last batch
        self._source_subscriptions: dict[str, Any] = {}
        self._reported = None  # the source whose figures /diagnostics reports
        self._pub = self.create_publisher(WheelSamples, 'friction_wheel/compensated',
                                          self.stream_qos)
        self.create_subscription(WheelSamples, 'friction_wheel/samples', self._on_samples,
                                 self.stream_qos)
        self._subscribe_source()

    def _wanted_source(self) -> str | None:
        """The configured curvature source other than the accelerometer, or None."""
        steering = self.config.steering
        return steering.curvature_source if steering.enabled \
            and steering.curvature_source in TOPICS else None

    def _subscribe_source(self) -> None:
        source = self._wanted_source()
        if source is None:
            return
        self._reported = source
        if source not in self._source_subscriptions:
            message, callback = {'yaw_rate': (Imu, self._on_imu),
                                 'steering_angle': (SteeringWheelAngle, self._on_angle)}[source]
            self._source_subscriptions[source] = self.create_subscription(
                message, TOPICS[source], callback, self.stream_qos)

    def _max_age_s(self, source: str) -> float:
        """``yaw_rate_max_age_s`` or ``steering_angle_max_age_s``."""
        return getattr(self.config.steering, f'{source}_max_age_s')

    def on_stage_restart(self, reason: str) -> None:
        for source, track in self._tracks.items():
            track.max_age_s = self._max_age_s(source)
        self._subscribe_source()

    def _add(self, source: str, stamp: TimeMsg, value: float, usable: bool) -> None:
        """One value of `source`, NaN unless `usable` and finite."""
        if not usable or not math.isfinite(value):
            value = math.nan
            self._unusable[source] += 1
        self._messages[source] += 1
        self._tracks[source].add(stamp.sec + stamp.nanosec * 1e-9, value)

    def _on_imu(self, msg: Imu) -> None:
        """angular_velocity.z [rad/s, positive left]; covariance[0] = -1: not given."""
        self._add('yaw_rate', msg.header.stamp, msg.angular_velocity.z,
                  msg.angular_velocity_covariance[0] != -1.0)

    def _on_angle(self, msg: SteeringWheelAngle) -> None:
        """angle [rad, counter-clockwise positive]; any status but OK: not usable."""
        self._add('steering_angle', msg.header.stamp, msg.angle,
                  msg.status == SteeringWheelAngle.STATUS_OK)

    def _on_samples(self, msg: WheelSamples) -> None:
        flags_in = np.asarray(msg.flags, np.uint8)
        count = len(msg.lateral_force)
        self.track(msg.first_sequence, count, unusable_count(flags_in), msg.header.stamp)
        signal = None
        source = self._wanted_source()
        if source is not None:
            track = self._tracks[source]
            start = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            times = start + np.arange(count) / msg.sample_rate
            signal = track.sample(times).value
            newest = track.newest_stamp_s
            self._age_s = math.nan if newest is None or not count else times[-1] - newest
        used = self.stage.yaw_samples
        force, flags = self.timed(lambda: self.stage.process(
            np.asarray(msg.lateral_force), np.asarray(msg.lateral_acceleration),
            np.asarray(msg.vertical_acceleration), np.asarray(msg.speed), flags_in,
            signal if source == 'yaw_rate' else None,
            steering_angle_rad=signal if source == 'steering_angle' else None))
        self._last_batch = (count, max(0, self.stage.yaw_samples - used))
        self._period[0] += count
        self._period[1] += self._last_batch[1]
        msg.lateral_force = force
        msg.flags = np.asarray(flags, np.uint8).tobytes()
        self._pub.publish(msg)

    def extra_statuses(self) -> list[DiagnosticStatus]:
        """The curvature source, once one was configured (module docstring)."""
        samples, from_source = self._period
        self._period = [0, 0]
        source = self._reported
        if source is None:
            return []
        label = LABELS[source]
        share = from_source / samples if samples else 0.0
        configured = self.config.steering.curvature_source if self.config.steering.enabled \
            else 'none (steering.enabled false)'
        last_count, last_from_source = self._last_batch
        if self._wanted_source() is None:
            level, message = OK, 'lateral accelerometer (configured)'
        elif not last_count:
            level, message = WARN, 'no samples yet'
        elif last_from_source == last_count:
            level, message = OK, label
        elif last_from_source:
            level, message = WARN, f'{label}, lateral accelerometer where it was stale'
        else:
            level, message = WARN, f'lateral accelerometer: {label} stale or missing'
        track = self._tracks[source]
        values = {
            'configured_source': configured,
            f'share_from_{source}': f'{share:.3f}',
            f'{source}_age_s': f'{self._age_s:.3f}',
            f'{source}_max_age_s': track.max_age_s,
            f'{source}_messages': self._messages[source],
            f'{source}_not_usable': self._unusable[source],
            f'{source}_restarts': track.restarts,
        }
        return [self.diagnostics.status('curvature source', level, message, TOPICS[source],
                                        values)]


def main(args: list[str] | None = None) -> None:
    run_node(SteeringCompensationNode, 'steering_compensation_node', (ConfigError,), args)


if __name__ == '__main__':
    main()

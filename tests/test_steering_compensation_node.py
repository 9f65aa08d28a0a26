"""steering_compensation_node with `curvature_source: yaw_rate` and `steering_angle`
(report §2.2).

Two seconds of yaw rates on /vehicle/imu (or steering wheel angles on
/vehicle/steering_wheel_angle), then three seconds of wheel samples on the same clock: the
node's output equals the pure `SteeringStage` fed the values `SignalTrack` gives each
sample (the last second has none fresh: the accelerometer; one message is marked not
usable), and /diagnostics names the source of the latest batch and the share taken from it.
"""

from __future__ import annotations

from dataclasses import replace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu

from friction_msgs.msg import SteeringWheelAngle, WheelSamples
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.node_support import default_parameters_file
from friction_sensing.pipeline import SteeringStage
from friction_sensing.signal_track import SignalTrack

from node_processes import interrupt, start
from topic_probe import TopicProbe

RATE_HZ = 400.0
BATCH = 40
T0_S = 1000.0
YAW_SECONDS = 2.0
SAMPLE_SECONDS = 3.0
SPEED_MPS = 8.94
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
STATUS = 'steering_compensation_node: curvature source'


def stamp(seconds: float) -> Time:
    return Time(nanoseconds=round(seconds * 1e9))


def seconds(stamp_msg) -> float:
    """A header stamp in s, as the node converts it (sample times fall on the sources'
    stamps)."""
    return stamp_msg.sec + stamp_msg.nanosec * 1e-9


def yaw_rate(t_s: np.ndarray | float) -> np.ndarray | float:
    """rad/s, positive left."""
    return 0.15 * np.sin(2 * np.pi * 0.25 * t_s)


def imu_messages() -> list[Imu]:
    """100 Hz yaw rates from T0_S; one marked not available."""
    out = []
    for k in range(int(YAW_SECONDS * 100)):
        msg = Imu()
        msg.header.stamp = stamp(T0_S + k / 100.0).to_msg()
        msg.header.frame_id = 'base_link'
        msg.orientation_covariance[0] = -1.0
        msg.angular_velocity.z = yaw_rate(k / 100.0)
        if k == 50:
            msg.angular_velocity_covariance[0] = -1.0
        out.append(msg)
    return out


def angle_messages() -> list[SteeringWheelAngle]:
    """100 Hz steering wheel angles (rad, counter-clockwise positive) of the same path,
    ratio * atan(L r / v) with the default ratio and wheelbase; one J1939 'error'."""
    steering = load_pipeline_config(default_parameters_file()).steering
    out = []
    for k in range(int(YAW_SECONDS * 100)):
        msg = SteeringWheelAngle(source_address=0x0B)
        msg.header.stamp = stamp(T0_S + k / 100.0).to_msg()
        msg.angle = steering.steering_ratio * np.arctan(
            steering.wheelbase_m * yaw_rate(k / 100.0) / SPEED_MPS)
        if k == 50:
            msg.status, msg.angle = SteeringWheelAngle.STATUS_ERROR, float('nan')
        out.append(msg)
    return out


def usable(msg: Imu | SteeringWheelAngle) -> float:
    """The value the node takes from a message (NaN: not usable)."""
    if isinstance(msg, Imu):
        return msg.angular_velocity.z if msg.angular_velocity_covariance[0] != -1.0 \
            else float('nan')
    return msg.angle if msg.status == SteeringWheelAngle.STATUS_OK else float('nan')


SOURCES = {'yaw_rate': ('/vehicle/imu', Imu, imu_messages),
           'steering_angle': ('/vehicle/steering_wheel_angle', SteeringWheelAngle,
                              angle_messages)}


def sample_batches() -> list[WheelSamples]:
    rng = np.random.default_rng(3)
    n = int(SAMPLE_SECONDS * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    yaw = yaw_rate(t)
    force = 1275.0 * (1.0 + 20.0 * yaw / SPEED_MPS) + rng.normal(0.0, 15.0, n)
    accel = SPEED_MPS * yaw + rng.normal(0.0, 0.3, n)
    out = []
    for first in range(0, n, BATCH):
        part = slice(first, first + BATCH)
        msg = WheelSamples(first_sequence=first, sample_rate=RATE_HZ,
                           lateral_force=force[part].tolist(),
                           lateral_acceleration=accel[part].tolist(),
                           vertical_acceleration=[0.0] * BATCH, speed=[SPEED_MPS] * BATCH,
                           flags=bytes(BATCH))
        msg.header.stamp = stamp(T0_S + first / RATE_HZ).to_msg()
        out.append(msg)
    return out


def expected(source: str, inputs: list, batches: list[WheelSamples]
             ) -> tuple[np.ndarray, np.ndarray]:
    config = load_pipeline_config(default_parameters_file())
    config = replace(config, steering=replace(config.steering, curvature_source=source))
    track = SignalTrack(getattr(config.steering, f'{source}_max_age_s'))
    for msg in inputs:
        track.add(seconds(msg.header.stamp), usable(msg))
    stage = SteeringStage(config)
    forces, flags = [], []
    for msg in batches:
        signal = track.sample(seconds(msg.header.stamp) + np.arange(BATCH) / RATE_HZ).value
        key = 'yaw_rate_radps' if source == 'yaw_rate' else 'steering_angle_rad'
        force, flag = stage.process(np.asarray(msg.lateral_force),
                                    np.asarray(msg.lateral_acceleration),
                                    np.asarray(msg.vertical_acceleration),
                                    np.asarray(msg.speed), np.zeros(BATCH, np.uint8),
                                    **{key: signal})
        forces.append(force)
        flags.append(flag)
    return np.concatenate(forces), np.concatenate(flags)


def curvature_statuses(probe: TopicProbe) -> list[DiagnosticStatus]:
    return [s for array in probe.messages('/diagnostics') for s in array.status
            if s.name == STATUS]


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {v.key: v.value for v in status.values}


@pytest.mark.parametrize('source', list(SOURCES))
def test_the_node_takes_the_fresh_source_and_falls_back_to_the_accelerometer(source):
    topic, message_type, make_inputs = SOURCES[source]
    label = source.replace('_', ' ')
    inputs, batches = make_inputs(), sample_batches()
    proc = start('friction_sensing', 'steering_compensation_node', '--ros-args',
                 '-p', f'curvature_source:={source}', '-p', 'reliable:=true',
                 '-p', 'diagnostics_period_s:=0.2')
    try:
        with TopicProbe(f'steering_{source}_probe') as probe:
            probe.record('/friction_wheel/compensated', WheelSamples, RELIABLE)
            probe.record('/diagnostics', DiagnosticArray, 50)
            input_pub = probe.publisher(topic, message_type, RELIABLE)
            samples_pub = probe.publisher('/friction_wheel/samples', WheelSamples, RELIABLE)
            assert probe.wait_for(lambda: input_pub.get_subscription_count() >= 1
                                  and samples_pub.get_subscription_count() >= 1, 30)
            for msg in inputs:
                input_pub.publish(msg)
            assert probe.wait_for(lambda: any(
                values(s)[f'{source}_messages'] == str(len(inputs))
                for s in curvature_statuses(probe)), 20), f'the {label}s never all arrived'
            for msg in batches:
                samples_pub.publish(msg)
            assert probe.wait_for(lambda: len(probe.messages('/friction_wheel/compensated'))
                                  == len(batches), 30)
            assert probe.wait_for(lambda: curvature_statuses(probe)[-1].message
                                  == f'lateral accelerometer: {label} stale or missing', 10)
            statuses = curvature_statuses(probe)
            assert proc.poll() is None
    finally:
        code, out = interrupt(proc)
    assert code == 0 and 'Traceback' not in out, out
    received = probe.messages('/friction_wheel/compensated')
    force = np.concatenate([np.asarray(m.lateral_force) for m in received])
    flags = np.concatenate([np.asarray(m.flags, np.uint8) for m in received])
    want_force, want_flags = expected(source, inputs, batches)
    np.testing.assert_array_equal(force, want_force)
    np.testing.assert_array_equal(flags, want_flags)
    last = statuses[-1]
    assert last.level == DiagnosticStatus.WARN
    assert last.hardware_id == topic.lstrip('/')
    assert values(last)['configured_source'] == source
    assert values(last)[f'{source}_not_usable'] == '1'
    shares = [float(values(s)[f'share_from_{source}']) for s in statuses]
    assert max(shares) > 0.0, f'no report saw the {label} in use'


def test_a_runtime_switch_to_the_steering_angle_subscribes_and_reports_it():
    proc = start('friction_sensing', 'steering_compensation_node', '--ros-args',
                 '-p', 'curvature_source:=yaw_rate', '-p', 'diagnostics_period_s:=0.2')
    try:
        with TopicProbe('steering_switch_probe') as probe:
            probe.record('/diagnostics', DiagnosticArray, 50)
            angle_pub = probe.publisher('/vehicle/steering_wheel_angle', SteeringWheelAngle,
                                        RELIABLE)
            assert probe.wait_for(lambda: any(s.hardware_id == 'vehicle/imu'
                                              for s in curvature_statuses(probe)), 20)
            assert angle_pub.get_subscription_count() == 0
            value = Parameter('curvature_source', value='steering_angle').to_parameter_msg()
            result = probe.call(SetParameters, '/steering_compensation_node/set_parameters',
                                SetParameters.Request(parameters=[value])).results[0]
            assert result.successful, result.reason
            assert probe.wait_for(lambda: angle_pub.get_subscription_count() >= 1, 20)
            assert probe.wait_for(lambda: curvature_statuses(probe)[-1].hardware_id
                                  == 'vehicle/steering_wheel_angle', 20)
            last = values(curvature_statuses(probe)[-1])
            assert last['configured_source'] == 'steering_angle'
            assert last['steering_angle_max_age_s'] == '0.1'
            assert proc.poll() is None
    finally:
        code, out = interrupt(proc)
    assert code == 0 and 'Traceback' not in out, out

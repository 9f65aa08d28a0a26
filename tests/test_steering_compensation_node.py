"""steering_compensation_node with `curvature_source: yaw_rate` (report §2.2).

Two seconds of yaw rates on /vehicle/imu, then three seconds of wheel samples on the same
clock: the node's output equals the pure `SteeringStage` fed the yaw rate `YawRateTrack`
gives each sample (the last second has none fresh: the accelerometer), and /diagnostics
names the source of the latest batch and the share taken from the yaw rate.
"""

from __future__ import annotations

from dataclasses import replace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu

from friction_msgs.msg import WheelSamples
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.node_support import default_parameters_file
from friction_sensing.pipeline import SteeringStage
from friction_sensing.yaw_rate_track import YawRateTrack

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
    """A header stamp in s, as the node converts it (sample times fall on yaw stamps)."""
    return stamp_msg.sec + stamp_msg.nanosec * 1e-9


def imu_messages() -> list[Imu]:
    """100 Hz yaw rates (rad/s, positive left) from T0_S; one marked not available."""
    out = []
    for k in range(int(YAW_SECONDS * 100)):
        msg = Imu()
        msg.header.stamp = stamp(T0_S + k / 100.0).to_msg()
        msg.header.frame_id = 'base_link'
        msg.orientation_covariance[0] = -1.0
        msg.angular_velocity.z = 0.15 * np.sin(2 * np.pi * 0.25 * k / 100.0)
        if k == 50:
            msg.angular_velocity_covariance[0] = -1.0
        out.append(msg)
    return out


def sample_batches() -> list[WheelSamples]:
    rng = np.random.default_rng(3)
    n = int(SAMPLE_SECONDS * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    yaw = 0.15 * np.sin(2 * np.pi * 0.25 * t)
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


def expected(imus: list[Imu], batches: list[WheelSamples]) -> tuple[np.ndarray, np.ndarray]:
    config = load_pipeline_config(default_parameters_file())
    config = replace(config, steering=replace(config.steering, curvature_source='yaw_rate'))
    track = YawRateTrack(config.steering.yaw_rate_max_age_s)
    for msg in imus:
        usable = msg.angular_velocity_covariance[0] != -1.0
        track.add(seconds(msg.header.stamp), msg.angular_velocity.z if usable else float('nan'))
    stage = SteeringStage(config)
    forces, flags = [], []
    for msg in batches:
        yaw = track.sample(seconds(msg.header.stamp) + np.arange(BATCH) / RATE_HZ)
        yaw = yaw.yaw_rate_radps
        force, flag = stage.process(np.asarray(msg.lateral_force),
                                    np.asarray(msg.lateral_acceleration),
                                    np.asarray(msg.vertical_acceleration),
                                    np.asarray(msg.speed), np.zeros(BATCH, np.uint8), yaw)
        forces.append(force)
        flags.append(flag)
    return np.concatenate(forces), np.concatenate(flags)


def curvature_statuses(probe: TopicProbe) -> list[DiagnosticStatus]:
    return [s for array in probe.messages('/diagnostics') for s in array.status
            if s.name == STATUS]


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {v.key: v.value for v in status.values}


def test_the_node_takes_the_fresh_yaw_rate_and_falls_back_to_the_accelerometer():
    imus, batches = imu_messages(), sample_batches()
    proc = start('friction_sensing', 'steering_compensation_node', '--ros-args',
                 '-p', 'curvature_source:=yaw_rate', '-p', 'reliable:=true',
                 '-p', 'diagnostics_period_s:=0.2')
    try:
        with TopicProbe('steering_yaw_probe') as probe:
            probe.record('/friction_wheel/compensated', WheelSamples, RELIABLE)
            probe.record('/diagnostics', DiagnosticArray, 50)
            imu_pub = probe.publisher('/vehicle/imu', Imu, RELIABLE)
            samples_pub = probe.publisher('/friction_wheel/samples', WheelSamples, RELIABLE)
            assert probe.wait_for(lambda: imu_pub.get_subscription_count() >= 1
                                  and samples_pub.get_subscription_count() >= 1, 30)
            for msg in imus:
                imu_pub.publish(msg)
            assert probe.wait_for(lambda: any(
                values(s)['yaw_rate_messages'] == str(len(imus))
                for s in curvature_statuses(probe)), 20), 'the yaw rates never all arrived'
            for msg in batches:
                samples_pub.publish(msg)
            assert probe.wait_for(lambda: len(probe.messages('/friction_wheel/compensated'))
                                  == len(batches), 30)
            assert probe.wait_for(lambda: curvature_statuses(probe)[-1].message
                                  == 'lateral accelerometer: yaw rate stale or missing', 10)
            statuses = curvature_statuses(probe)
            assert proc.poll() is None
    finally:
        code, out = interrupt(proc)
    assert code == 0 and 'Traceback' not in out, out
    received = probe.messages('/friction_wheel/compensated')
    force = np.concatenate([np.asarray(m.lateral_force) for m in received])
    flags = np.concatenate([np.asarray(m.flags, np.uint8) for m in received])
    want_force, want_flags = expected(imus, batches)
    np.testing.assert_array_equal(force, want_force)
    np.testing.assert_array_equal(flags, want_flags)
    last = statuses[-1]
    assert last.level == DiagnosticStatus.WARN
    assert values(last)['configured_source'] == 'yaw_rate'
    assert values(last)['yaw_rate_not_usable'] == '1'
    shares = [float(values(s)['share_from_yaw_rate']) for s in statuses]
    assert max(shares) > 0.0, 'no report saw the yaw rate in use'

"""vehicle_bus_node: J1939 frames on python-can's virtual bus (in process) and the
installed executable with its simulated truck, over DDS."""

from __future__ import annotations

from collections.abc import Iterator
import math
from pathlib import Path
import threading
import time

import can
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import TwistStamped
from graph_runner import latest_status, latest_values
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from sensor_msgs.msg import Imu

from daq_driver.j1939_decoding import CAN_ERR_BUSOFF, PGN_CCVS1, PGN_VDC2, frame_id
from daq_driver.vehicle_bus_node import VehicleBusNode
from friction_msgs.msg import SteeringWheelAngle

from node_processes import finish, interrupt, start
from topic_probe import TopicProbe

LOG = Path(__file__).resolve().parents[1] / 'src/daq_driver/test/data/vehicle_bus.log'
DEEP_BEST_EFFORT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
TOPICS = {'/vehicle/twist': TwistStamped, '/vehicle/imu': Imu,
          '/vehicle/steering_wheel_angle': SteeringWheelAngle}


class InProcess:
    """The node in a context of its own, spun on a thread, fed through a virtual bus; a
    TopicProbe records what it publishes over DDS."""

    def __init__(self, channel: str, probe: TopicProbe) -> None:
        # timeouts long enough that a loaded machine's scheduling never makes a signal
        # stale between two frames sent together
        self.probe = probe
        for topic, msg_type in TOPICS.items():
            probe.record(topic, msg_type, DEEP_BEST_EFFORT)
        probe.record('/diagnostics', DiagnosticArray, 10)
        self.context = Context()
        rclpy.init(context=self.context)
        overrides = [Parameter('interface', value='virtual'),
                     Parameter('channel', value=channel), Parameter('simulate', value=False),
                     Parameter('diagnostics_period_s', value=0.1),
                     *(Parameter(f'{name}.timeout_s', value=STALE_AFTER_S)
                       for name in ('speed', 'yaw_rate', 'steering_wheel_angle',
                                    'lateral_acceleration'))]
        self.node = VehicleBusNode(context=self.context, parameter_overrides=overrides)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        self.bus = can.Bus(interface='virtual', channel=channel)
        publishers = [self.node._twist_pub, self.node._imu_pub, self.node._steering_pub]
        assert probe.wait_for(lambda: all(p.get_subscription_count() for p in publishers), 20)

    def _spin(self) -> None:
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:
                if self.context.ok():
                    raise
                return

    def got(self, topic: str) -> list:
        return self.probe.messages(topic)

    def wait_for(self, predicate, timeout: float = 10.0) -> bool:
        return self.probe.wait_for(predicate, timeout)

    def send(self, *frames: can.Message) -> None:
        for frame in frames:
            self.bus.send(frame)

    def status(self, what: str) -> DiagnosticStatus | None:
        return latest_status(self.got('/diagnostics'), f'vehicle_bus_node: {what}')

    def close(self) -> None:
        self.bus.shutdown()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5)
        self.node.destroy_node()


@pytest.fixture
def graph(request) -> Iterator[InProcess]:
    with TopicProbe('vehicle_probe') as probe:
        run = InProcess(f'vehicle_{request.node.name}'[:40], probe)
        yield run
        run.close()


def ccvs1(raw_speed: int) -> can.Message:
    return can.Message(arbitration_id=frame_id(PGN_CCVS1, 0), data=bytes(
        [0xFF, raw_speed & 0xFF, raw_speed >> 8, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]))


def vdc2(steer: int, yaw: int, lateral: int) -> can.Message:
    return can.Message(arbitration_id=frame_id(PGN_VDC2, 0x0B), data=bytes(
        [steer & 0xFF, steer >> 8, 0xFF, yaw & 0xFF, yaw >> 8, lateral & 0xFF, lateral >> 8,
         0xFF]))


STALE_AFTER_S = 0.5
ZERO_STEER, ZERO_YAW, ZERO_LAT = round(31.374 * 1024), round(3.92 * 8192), round(15.687 * 2048)


def test_frames_become_standard_messages(graph: InProcess) -> None:
    yaw_raw = ZERO_YAW + 819                                  # +0.1 rad/s
    graph.send(vdc2(ZERO_STEER + 1024, yaw_raw, ZERO_LAT + 2048), ccvs1(12800))
    assert graph.wait_for(lambda: graph.got('/vehicle/twist') and graph.got('/vehicle/imu')
                          and graph.got('/vehicle/steering_wheel_angle'))
    twist = graph.got('/vehicle/twist')[-1]
    assert twist.twist.linear.x == pytest.approx(50 / 3.6)
    assert twist.twist.angular.z == pytest.approx(0.1, abs=1 / 8192)
    assert twist.header.frame_id == 'base_link'
    imu = graph.got('/vehicle/imu')[-1]
    assert imu.orientation_covariance[0] == -1.0
    assert imu.angular_velocity.z == pytest.approx(0.1, abs=1 / 8192)
    assert imu.angular_velocity_covariance[0] != -1.0
    assert imu.linear_acceleration.y == pytest.approx(1.0, abs=1 / 2048)
    assert math.isnan(imu.angular_velocity.x) and math.isnan(imu.linear_acceleration.z)
    steering = graph.got('/vehicle/steering_wheel_angle')[-1]
    assert steering.status == SteeringWheelAngle.STATUS_OK and steering.source_address == 11
    assert steering.angle == pytest.approx(1.0, abs=1 / 1024)
    assert graph.wait_for(lambda: (s := graph.status('J1939 bus')) is not None
                          and s.level == DiagnosticStatus.OK)


def test_unavailable_stale_and_bus_off_are_never_numbers(graph: InProcess) -> None:
    graph.send(vdc2(0xFFFF, 0xFE00, ZERO_LAT))                 # angle n/a, yaw error
    assert graph.wait_for(lambda: len(graph.got('/vehicle/imu')) == 1)
    imu = graph.got('/vehicle/imu')[0]
    assert imu.angular_velocity_covariance[0] == -1.0 and math.isnan(imu.angular_velocity.z)
    assert imu.linear_acceleration.y == pytest.approx(0.0, abs=1e-3)
    steering = graph.got('/vehicle/steering_wheel_angle')[0]
    assert steering.status == SteeringWheelAngle.STATUS_NOT_AVAILABLE
    assert math.isnan(steering.angle)

    graph.send(vdc2(ZERO_STEER, ZERO_YAW, ZERO_LAT), ccvs1(0xFF00))      # speed n/a
    assert graph.wait_for(lambda: len(graph.got('/vehicle/twist')) == 1)
    assert math.isnan(graph.got('/vehicle/twist')[0].twist.linear.x)
    time.sleep(STALE_AFTER_S + 0.05)                    # time passes: the yaw rate goes stale
    graph.send(ccvs1(6400))
    assert graph.wait_for(lambda: len(graph.got('/vehicle/twist')) == 2)
    twist = graph.got('/vehicle/twist')[1]
    assert twist.twist.linear.x == pytest.approx(25 / 3.6) and math.isnan(twist.twist.angular.z)
    assert graph.wait_for(lambda: (s := graph.status('yaw_rate')) is not None
                          and s.message == 'stale')

    graph.send(can.Message(arbitration_id=CAN_ERR_BUSOFF, is_error_frame=True,
                           is_extended_id=False, data=bytes(8)))
    assert graph.wait_for(lambda: (s := graph.status('J1939 bus')) is not None
                          and s.level == DiagnosticStatus.ERROR and s.message == 'bus off')
    assert graph.status('speed').message == 'bus off'
    values = latest_values(graph.got('/diagnostics'), 'vehicle_bus_node: J1939 bus')
    assert values['bus_off_count'] == '1' and values['frames_bus_error'] == '1'
    speed = latest_values(graph.got('/diagnostics'), 'vehicle_bus_node: speed')
    assert speed['count_not_available'] == '1' and speed['value'] == ''


def test_candump_log_replayed_into_the_node(graph: InProcess) -> None:
    start = time.monotonic()
    for frame in can.LogReader(LOG):                 # at the recorded pace (2 s)
        time.sleep(max(0.0, start + frame.timestamp - time.monotonic()))
        graph.send(frame)
    ccvs1_decoded = 20                   # 18 regular, one not available, one error
    assert graph.wait_for(lambda: len(graph.got('/vehicle/twist')) == ccvs1_decoded)
    speeds = [m.twist.linear.x for m in graph.got('/vehicle/twist')]
    assert sum(math.isnan(v) for v in speeds) == 2
    assert all(v == pytest.approx(40 / 3.6, abs=1 / 512) for v in speeds if not math.isnan(v))
    assert graph.wait_for(lambda: len(graph.got('/vehicle/imu')) == 172)
    assert sum(m.angular_velocity_covariance[0] == -1.0
               for m in graph.got('/vehicle/imu')) == 1          # the reserved raw
    assert graph.wait_for(lambda: (v := latest_values(
        graph.got('/diagnostics'), 'vehicle_bus_node: J1939 bus'))
        and v['frames_unknown_source'] == '1' and v['frames_wrong_length'] == '1'
        and v['frames_bus_error'] == '1')
    assert graph.status('J1939 bus').level == DiagnosticStatus.WARN


@pytest.mark.parametrize(('param', 'expected'), [
    ('vdc2.source_address:=254', 'vdc2.source_address out of range'),
    ('interface:=floppy', "unknown python-can interface 'floppy'"),
    ('sim.scenario:=nowhere', "scenario 'nowhere' not found"),
])
def test_a_bad_parameter_is_one_clear_line(param: str, expected: str) -> None:
    code, out = finish(start('daq_driver', 'vehicle_bus_node', '--ros-args', '-p', param),
                       timeout=60)
    assert code != 0 and expected in out and 'Traceback' not in out, out


def test_executable_with_the_simulated_truck():
    with TopicProbe('vehicle_bus_probe') as probe:
        probe.record('/vehicle/twist', TwistStamped, qos_profile_sensor_data)
        probe.record('/diagnostics', DiagnosticArray, 10)
        proc = start('daq_driver', 'vehicle_bus_node', '--ros-args', '-p',
                     'speed.timeout_s:=1.0', '-p', 'yaw_rate.timeout_s:=1.0')
        try:
            assert probe.wait_for(lambda: len(probe.messages('/vehicle/twist')) >= 10, 30)
            assert probe.wait_for(lambda: (s := latest_status(
                probe.messages('/diagnostics'), 'vehicle_bus_node: J1939 bus')) is not None
                and s.level == DiagnosticStatus.OK, 10)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    speeds = [m.twist.linear.x for m in probe.messages('/vehicle/twist')]
    assert all(v == pytest.approx(30 * 0.44704, abs=0.01) for v in speeds)   # skid pad 30 mph
    assert all(m.twist.angular.z == pytest.approx(0.0, abs=1e-3)
               for m in probe.messages('/vehicle/twist'))


def test_a_missing_can_interface_is_reported_and_retried():
    with TopicProbe('vehicle_bus_probe') as probe:
        probe.record('/diagnostics', DiagnosticArray, 10)
        proc = start('daq_driver', 'vehicle_bus_node', '--ros-args', '-p',
                     'interface:=socketcan', '-p', 'channel:=can_absent', '-p',
                     'simulate:=false')
        try:
            assert probe.wait_for(lambda: (s := latest_status(
                probe.messages('/diagnostics'), 'vehicle_bus_node: J1939 bus')) is not None
                and s.level == DiagnosticStatus.ERROR and 'can_absent' in s.message, 30)
            assert probe.wait_for(lambda: int(latest_values(
                probe.messages('/diagnostics'), 'vehicle_bus_node: J1939 bus'
            )['link_errors']) >= 2, 10)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    assert 'CAN bus unusable' in out and 'Traceback' not in out

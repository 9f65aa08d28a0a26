"""J1939 vehicle-bus node: speed, yaw rate, steering wheel angle and lateral acceleration.

Reads SocketCAN (or any python-can interface) on a reader thread, decodes CCVS1 and VDC2
with `J1939Decoder` and publishes, each frame as it arrives:
  * `vehicle/twist` (geometry_msgs/TwistStamped, on CCVS1): linear.x the wheel-based
    speed, angular.z the yaw rate, NaN where that signal is not usable now;
  * `vehicle/imu` (sensor_msgs/Imu, on VDC2): angular_velocity.z the yaw rate,
    linear_acceleration.y the lateral acceleration; orientation_covariance[0] = -1
    (REP-145: no orientation), and a vector's covariance[0] = -1 with NaN values while
    its signal is not usable; axes that VDC2 does not measure are NaN;
  * `vehicle/steering_wheel_angle` (friction_msgs/SteeringWheelAngle, on VDC2).
Not-available, error and out-of-range values, stale signals (per-signal timeouts), frames
of the wrong length or sender, bus errors and bus-off are counted and reported on
`/diagnostics`, never published as numbers. With `simulate` the node runs a simulated
truck (`vehicle_bus_sim`) on python-can's virtual bus and reads it back the same way.
"""

from __future__ import annotations

import math
import queue
import threading
import time

import can
from geometry_msgs.msg import TwistStamped
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Imu

from daq_driver.errors import DaqError
from daq_driver.j1939_decoding import (
    PGN_CCVS1,
    PGN_VDC2,
    SIGNAL_NAMES,
    FrameKind,
    FrameResult,
    J1939Decoder,
    SignalStatus,
    can_filters,
)
from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.vehicle_bus_sim import FrameGenerator, TruckProfile
from daq_driver.vehicle_bus_state import VehicleBusState
from friction_msgs.msg import SteeringWheelAngle
from roadwatch_driver.staleness import RecentGrowth
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

DEFAULT_TIMEOUTS_S = {'speed': 0.3, 'yaw_rate': 0.1, 'steering_wheel_angle': 0.1,
                      'lateral_acceleration': 0.1}
"""Three CCVS1 periods (100 ms) and ten VDC2 periods (10 ms)."""

STEERING_STATUS = {SignalStatus.OK: SteeringWheelAngle.STATUS_OK,
                   SignalStatus.NOT_AVAILABLE: SteeringWheelAngle.STATUS_NOT_AVAILABLE,
                   SignalStatus.ERROR: SteeringWheelAngle.STATUS_ERROR,
                   SignalStatus.OUT_OF_RANGE: SteeringWheelAngle.STATUS_OUT_OF_RANGE}
REOPEN_S = 1.0
NAN = math.nan


def _describe(text: str, **ranges) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, read_only=True, **ranges)


def _positive(high: float) -> list[FloatingPointRange]:
    return [FloatingPointRange(from_value=1e-3, to_value=high)]


def _measured_axis(vector, covariance, axis: str, value: float | None,
                   variance: float) -> None:
    """Fill an Imu vector of which only `axis` is measured: the others NaN; the whole
    vector marked unavailable (covariance[0] = -1, NaN) when `value` is None."""
    vector.x = vector.y = vector.z = NAN
    if value is None:
        covariance[0] = -1.0
        return
    setattr(vector, axis, value)
    index = 'xyz'.index(axis)
    covariance[4 * index] = variance


class VehicleBusNode(Node):
    """Publishes the truck's J1939 speed, yaw rate, steering angle and lateral acceleration."""

    def __init__(self, **kwargs) -> None:
        super().__init__('vehicle_bus_node', **kwargs)
        d = self.declare_parameter
        d('interface', 'virtual', _describe('python-can interface: socketcan on the truck'))
        d('channel', 'vehicle_sim', _describe('CAN channel, e.g. can0'))
        d('simulate', True, _describe('run a simulated truck on the virtual bus channel'))
        d('sim.scenario', 'skid_pad_30mph', _describe('scenario the simulated truck drives'))
        d('sim.wheelbase_m', 5.0, _describe('m, of the simulated truck', floating_point_range=
                                            _positive(20.0)))
        d('sim.steering_ratio', 20.0, _describe('steering wheel to road wheel angle ratio',
                                                floating_point_range=_positive(100.0)))
        sa_range = [IntegerRange(from_value=0, to_value=253)]
        d('ccvs1.source_address', 0, _describe('J1939 sender of CCVS1 (0: engine #1)',
                                               integer_range=sa_range))
        d('vdc2.source_address', 11, _describe(
            'J1939 sender of VDC2 (11 = 0x0B: brakes system controller)',
            integer_range=sa_range))
        for name, timeout in DEFAULT_TIMEOUTS_S.items():
            d(f'{name}.timeout_s', timeout, _describe(
                f's; {name} older than this is stale', floating_point_range=_positive(60.0)))
        d('yaw_rate_variance', 0.0, _describe('(rad/s)^2 in vehicle/imu; 0: unknown'))
        d('lateral_acceleration_variance', 0.0, _describe('(m/s^2)^2 in vehicle/imu; 0: unknown'))
        d('rejected_window_s', 5.0, _describe(
            's; /diagnostics warns while a frame was refused or a bus error seen this recently',
            floating_point_range=_positive(600.0)))
        d('frame_id', 'base_link', _describe('header frame_id of the vehicle messages'))
        d('diagnostics_period_s', 1.0, _describe('s between /diagnostics reports',
                                                 floating_point_range=_positive(60.0)))
        p = self.get_parameter
        self._interface, self._channel = p('interface').value, p('channel').value
        self._frame_id = p('frame_id').value
        self._rejected = RecentGrowth(p('rejected_window_s').value)
        self._variances = (p('yaw_rate_variance').value,
                           p('lateral_acceleration_variance').value)
        try:
            self._decoder = J1939Decoder({PGN_CCVS1: p('ccvs1.source_address').value,
                                          PGN_VDC2: p('vdc2.source_address').value})
            self._state = VehicleBusState({n: p(f'{n}.timeout_s').value for n in SIGNAL_NAMES})
        except ValueError as error:
            raise DaqError(str(error)) from error
        if self._interface not in can.VALID_INTERFACES:
            raise DaqError(f'unknown python-can interface {self._interface!r}; use one of '
                           f'{sorted(can.VALID_INTERFACES)}')

        self._twist_pub = self.create_publisher(TwistStamped, 'vehicle/twist',
                                                qos_profile_sensor_data)
        self._imu_pub = self.create_publisher(Imu, 'vehicle/imu', qos_profile_sensor_data)
        self._steering_pub = self.create_publisher(
            SteeringWheelAngle, 'vehicle/steering_wheel_angle', qos_profile_sensor_data)
        self._diagnostics = DiagnosticsPublisher(self)

        self._simulator: tuple[can.BusABC, FrameGenerator, float] | None = None
        if p('simulate').value:
            if self._interface != 'virtual':
                raise DaqError('simulate needs interface virtual')
            self._start_simulator()

        self._frames: queue.Queue[tuple[can.Message, float]] = queue.Queue()
        self._link_error = ''
        self._link_errors = 0
        self._bus_off_logged = False
        self._running = True
        self._wake = self.create_guard_condition(self._drain)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.create_timer(p('diagnostics_period_s').value, self._report)
        self.get_logger().info(f'reading J1939 from {self._interface}:{self._channel}'
                               + (' (simulated truck)' if self._simulator else ''))

    # --- the bus ----------------------------------------------------------------------
    def _start_simulator(self) -> None:
        p = self.get_parameter
        profile = TruckProfile.from_scenario(
            load_scenario(resolve_scenario(p('sim.scenario').value)))
        generator = FrameGenerator(profile, self._decoder, p('sim.wheelbase_m').value,
                                   p('sim.steering_ratio').value)
        bus = can.Bus(interface='virtual', channel=self._channel)
        self._simulator = (bus, generator, time.monotonic())
        self.create_timer(0.005, self._simulate)

    def _simulate(self) -> None:
        bus, generator, t0 = self._simulator
        for frame in generator.frames_until(time.monotonic() - t0):
            bus.send(frame)

    def _open(self) -> can.BusABC:
        # Kernel filters on SocketCAN; elsewhere python-can would filter in this process,
        # no cheaper than the decoder's own PGN look-up, and drop the error frames too.
        filters = can_filters() if self._interface == 'socketcan' else None
        return can.Bus(interface=self._interface, channel=self._channel, can_filters=filters)

    def _read(self) -> None:
        """Reader thread: frames with their receive time go to the executor."""
        bus = None
        while self._running:
            try:
                if bus is None:
                    bus = self._open()
                    self._link_error = ''
                msg = bus.recv(timeout=0.1)
            except (can.CanError, OSError, ValueError) as error:
                self._link_error = f'{self._interface}:{self._channel}: {error}'
                self._link_errors += 1
                if bus is not None:
                    bus.shutdown()
                    bus = None
                self._wake.trigger()
                time.sleep(REOPEN_S)
                continue
            if msg is not None:
                self._frames.put((msg, time.monotonic()))
                self._wake.trigger()
        if bus is not None:
            bus.shutdown()

    def _drain(self) -> None:
        if self._link_error:
            self.get_logger().error(f'CAN bus unusable: {self._link_error}; retrying',
                                    throttle_duration_sec=10.0)
        while True:
            try:
                msg, received = self._frames.get_nowait()
            except queue.Empty:
                return
            result = self._decoder.decode(msg)
            self._state.update(result, received)
            if self._state.bus_off != self._bus_off_logged:
                self._bus_off_logged = self._state.bus_off
                log = self.get_logger()
                (log.error if self._state.bus_off else log.info)(
                    'CAN controller bus-off' if self._state.bus_off else 'bus-off ended')
            if result.kind is FrameKind.DECODED:
                if result.pgn == PGN_CCVS1:
                    self._publish_twist(received)
                else:
                    self._publish_vdc2(result)

    # --- messages ---------------------------------------------------------------------
    def _header(self, msg) -> None:
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self._frame_id

    def _publish_twist(self, now: float) -> None:
        """On CCVS1: its speed, and the yaw rate while it is fresh (NaN: not usable)."""
        msg = TwistStamped()
        self._header(msg)
        speed, yaw = self._state.reading('speed', now), self._state.reading('yaw_rate', now)
        msg.twist.linear.x = NAN if speed.value is None else speed.value
        msg.twist.angular.z = NAN if yaw.value is None else yaw.value
        self._twist_pub.publish(msg)

    def _publish_vdc2(self, result: FrameResult) -> None:
        """On VDC2: the Imu and the steering wheel angle of this frame."""
        yaw = result.signals['yaw_rate']
        lateral = result.signals['lateral_acceleration']
        imu = Imu()
        self._header(imu)
        imu.orientation_covariance[0] = -1.0
        _measured_axis(imu.angular_velocity, imu.angular_velocity_covariance, 'z', yaw.value,
                       self._variances[0])
        _measured_axis(imu.linear_acceleration, imu.linear_acceleration_covariance, 'y',
                       lateral.value, self._variances[1])
        self._imu_pub.publish(imu)

        angle = result.signals['steering_wheel_angle']
        steering = SteeringWheelAngle(source_address=result.source_address,
                                      status=STEERING_STATUS[angle.status])
        self._header(steering)
        steering.angle = NAN if angle.value is None else angle.value
        self._steering_pub.publish(steering)

    # --- health -----------------------------------------------------------------------
    def _report(self) -> None:
        now = time.monotonic()
        frames = self._state.frames
        rejected = self._rejected.update(now, frames[FrameKind.BUS_ERROR]
                                         + frames[FrameKind.WRONG_LENGTH]
                                         + frames[FrameKind.UNKNOWN_SOURCE])
        counts = {f'frames_{kind.name.lower()}': frames[kind] for kind in FrameKind}
        bus_values = {**counts, 'bus_off_count': self._state.bus_off_count,
                      'link_errors': self._link_errors,
                      'ccvs1_source_address': self._decoder.source_addresses[PGN_CCVS1],
                      'vdc2_source_address': self._decoder.source_addresses[PGN_VDC2]}
        if self._link_error:
            level, message = ERROR, self._link_error
        elif self._state.bus_off:
            level, message = ERROR, 'bus off'
        elif frames[FrameKind.DECODED] == 0:
            level, message = ERROR, 'no CCVS1 or VDC2 frame received'
        elif rejected:
            level = WARN
            message = (f'receiving; {rejected} bus error(s) or refused frame(s) in the last '
                       f'{self._rejected.window_s:g} s')
        else:
            level, message = OK, 'receiving'
        hardware_id = f'{self._interface}:{self._channel}'
        statuses = [self._diagnostics.status('J1939 bus', level, message, hardware_id,
                                             bus_values)]
        for name in SIGNAL_NAMES:
            reading = self._state.reading(name, now)
            bad = {status.value: self._state.signal_statuses[(name, status)]
                   for status in SignalStatus if status is not SignalStatus.OK}
            values = {'state': reading.state, 'age_s': f'{reading.age_s:.3f}',
                      'source_address': reading.source_address,
                      'value': '' if reading.value is None else f'{reading.value:.4f}',
                      **{f'count_{k.replace(" ", "_")}': v for k, v in bad.items()}}
            ok = reading.state == 'ok'
            statuses.append(self._diagnostics.status(
                name, OK if ok else WARN, reading.state, hardware_id, values))
        self._diagnostics.publish(*statuses)

    def destroy_node(self) -> None:
        self._running = False
        self._reader.join(timeout=2.0)
        if self._simulator is not None:
            self._simulator[0].shutdown()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    run_node(VehicleBusNode, 'vehicle_bus_node', (DaqError, InvalidParameterValueException),
             args)


if __name__ == '__main__':
    main()

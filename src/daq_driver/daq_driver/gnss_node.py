"""GNSS node: NMEA 0183 over RS-232/USB -> NavSatFix, velocity and time reference.

Reads the receiver with pyserial (`roadwatch_driver.serial_link`: non-blocking reads,
reconnect with backoff) and parses it with `NmeaParser`, or (`source: gpsd`) takes gpsd's
JSON reports (`gpsd_client`), and publishes:
  * `gnss/fix` (sensor_msgs/NavSatFix) on each GGA: status, position and the
    HDOP-based covariance (COVARIANCE_TYPE_APPROXIMATED); without a fix, STATUS_NO_FIX
    with NaN position and COVARIANCE_TYPE_UNKNOWN, also once per diagnostics period
    while the receiver is quiet;
  * `gnss/vel` (geometry_msgs/TwistStamped, ENU as nmea_navsat_driver): linear.x east,
    linear.y north, from the speed and course over ground (RMC or VTG);
  * `gnss/time_reference` (sensor_msgs/TimeReference): the receiver's UTC (RMC).
Bad checksums, malformed sentences, no fix and silence (no valid sentence for
`fix_timeout_s`) are counted and reported on /diagnostics. With `simulate` the node
writes a simulated receiver's NMEA to a pty of its own and reads it back through the
same serial path.
"""

from __future__ import annotations

from dataclasses import asdict
import math
import os
import tempfile
import time

from geometry_msgs.msg import TwistStamped
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import NavSatFix, NavSatStatus, TimeReference

from daq_driver.errors import DaqError
from daq_driver.gnss_sim import GnssRoute, SimulatedReceiver
from daq_driver.gpsd_client import GpsdLink, GpsdParser
from daq_driver.nmea_parsing import Fix, NmeaParser, NoFix, UtcTime, Velocity
from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.vehicle_bus_sim import TruckProfile
from roadwatch_driver.errors import RoadWatchError
from roadwatch_driver.serial_link import SerialLink, SerialLinkConfig
from roadwatch_driver.staleness import FreshnessTracker, RecentGrowth
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node


def _describe(text: str, **ranges) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, read_only=True, **ranges)


def _positive(high: float) -> list[FloatingPointRange]:
    return [FloatingPointRange(from_value=1e-3, to_value=high)]


class GnssNode(Node):
    """Publishes the GNSS receiver's fix, velocity over ground and UTC time."""

    def __init__(self, **kwargs) -> None:
        super().__init__('gnss_node', **kwargs)
        d = self.declare_parameter
        d('source', 'nmea', _describe('nmea: the receiver on a serial port; gpsd: a gpsd'))
        d('gpsd.host', '127.0.0.1', _describe('host of gpsd'))
        d('gpsd.port', 2947, _describe('TCP port of gpsd'))
        d('port', '/dev/ttyUSB1', _describe('serial device of the receiver'))
        d('baudrate', 4800, _describe('serial speed, 8N1 (NMEA 0183: 4800)'))
        d('frame_id', 'gnss', _describe('header frame_id: the antenna'))
        d('fix_timeout_s', 2.0, _describe('s without a valid sentence: the receiver is quiet',
                                          floating_point_range=_positive(60.0)))
        d('poll_period_s', 0.02, _describe('s between non-blocking reads',
                                           floating_point_range=_positive(1.0)))
        d('diagnostics_period_s', 1.0, _describe('s between /diagnostics reports',
                                                 floating_point_range=_positive(60.0)))
        d('rejected_window_s', 5.0, _describe(
            's; /diagnostics warns while a sentence was rejected this recently',
            floating_point_range=_positive(600.0)))
        d('simulate', True, _describe('write a simulated receiver to a pty and read it'))
        d('sim.scenario', 'skid_pad_30mph', _describe('scenario whose route is driven'))
        d('sim.rate_hz', 1.0, _describe('epochs per second of the simulated receiver',
                                        floating_point_range=_positive(50.0)))
        p = self.get_parameter
        self._frame_id = p('frame_id').value
        self._simulator: SimulatedReceiver | None = None
        port = p('port').value
        source = p('source').value
        if source not in ('nmea', 'gpsd'):
            raise DaqError(f"unknown GNSS source {source!r}; use 'nmea' or 'gpsd'")
        if source == 'nmea' and p('simulate').value:
            profile = TruckProfile.from_scenario(
                load_scenario(resolve_scenario(p('sim.scenario').value)))
            port = os.path.join(tempfile.mkdtemp(prefix='gnss_sim_'), 'ttyGNSS')
            self._simulator = SimulatedReceiver(GnssRoute(profile), p('sim.rate_hz').value,
                                                link_path=port).__enter__()
        if source == 'gpsd':
            host, gpsd_port = p('gpsd.host').value, p('gpsd.port').value
            self._port = f'gpsd:{host}:{gpsd_port}'
            self._link: SerialLink | GpsdLink = GpsdLink(host, gpsd_port)
            self._parser: NmeaParser | GpsdParser = GpsdParser()
        else:
            self._port = port
            self._link = SerialLink(SerialLinkConfig(
                port=port, baudrate=p('baudrate').value, read_timeout_s=0.0,
                device='the GNSS receiver'))
            self._parser = NmeaParser()
        self._freshness = FreshnessTracker(p('fix_timeout_s').value)
        self._rejected = RecentGrowth(p('rejected_window_s').value)
        self._started = time.monotonic()
        self._last_fix: Fix | None = None
        self._last_no_fix = False
        self._reported_error: str | None = None

        self._fix_pub = self.create_publisher(NavSatFix, 'gnss/fix', qos_profile_sensor_data)
        self._vel_pub = self.create_publisher(TwistStamped, 'gnss/vel', qos_profile_sensor_data)
        self._time_pub = self.create_publisher(TimeReference, 'gnss/time_reference',
                                               qos_profile_sensor_data)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_timer(p('poll_period_s').value, self._poll)
        self.create_timer(p('diagnostics_period_s').value, self._report)
        self.get_logger().info(f'reading {source} from {self._port}'
                               + (' (simulated receiver)' if self._simulator else ''))

    def _poll(self) -> None:
        data = self._link.read_available()
        error = self._link.last_error
        if error and error != self._reported_error:
            self._reported_error = error
            self.get_logger().error(f'{error}; retrying')
        elif self._link.connected and self._reported_error is not None:
            self._reported_error = None
            self.get_logger().info(f'{self._port} connected again')
        if not data:
            return
        velocity = None
        for event in self._parser.feed(data, time.monotonic()):
            self._freshness.update(event.receive_time_s)     # the receiver is talking
            if isinstance(event, Fix):
                self._last_fix, self._last_no_fix = event, False
                self._publish_fix(event)
            elif isinstance(event, NoFix):
                self._last_no_fix = True
                if event.sentence == 'GGA':
                    self._publish_fix(None)
            elif isinstance(event, Velocity):
                velocity = event     # RMC and VTG of one epoch: publish it once
            elif isinstance(event, UtcTime):
                self._publish_time(event)
        if velocity is not None:
            self._publish_velocity(velocity)

    def _header(self, msg) -> None:
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self._frame_id

    def _publish_fix(self, fix: Fix | None) -> None:
        msg = NavSatFix()
        self._header(msg)
        msg.status.service = NavSatStatus.SERVICE_GPS
        if fix is None:
            msg.status.status = NavSatStatus.STATUS_NO_FIX
            msg.latitude = msg.longitude = msg.altitude = math.nan
            msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        else:
            msg.status.status = fix.status
            msg.latitude, msg.longitude = fix.latitude_deg, fix.longitude_deg
            msg.altitude = fix.altitude_m
            msg.position_covariance = list(fix.position_covariance)
            msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
        self._fix_pub.publish(msg)

    def _publish_velocity(self, velocity: Velocity) -> None:
        msg = TwistStamped()
        self._header(msg)
        course = velocity.course_rad
        if not math.isfinite(course):     # no course: at rest 0, moving unknown (NaN)
            course = 0.0 if velocity.speed_mps == 0.0 else math.nan
        msg.twist.linear.x = velocity.speed_mps * math.sin(course)
        msg.twist.linear.y = velocity.speed_mps * math.cos(course)
        self._vel_pub.publish(msg)

    def _publish_time(self, event: UtcTime) -> None:
        msg = TimeReference(source=self._frame_id)
        self._header(msg)
        msg.time_ref = Time(nanoseconds=round(event.utc.timestamp() * 1e9)).to_msg()
        self._time_pub.publish(msg)

    def _report(self) -> None:
        now = time.monotonic()
        fresh = self._freshness.is_fresh(now)
        silence = self._freshness.silence_s(now)
        counters = self._parser.counters
        rejected = self._rejected.update(
            now, getattr(counters, 'bad_checksum', 0) + counters.malformed)
        if not fresh:
            self._publish_fix(None)        # the last fix is no longer a position
        if not self._link.connected:
            level, message = ERROR, self._link.last_error or 'port closed'
        elif not fresh:
            since = silence if math.isfinite(silence) else now - self._started
            level, message = ERROR, f'receiver quiet: no valid sentence for {since:.1f} s'
        elif self._last_no_fix:
            level, message = ERROR, 'no fix'
        elif rejected:
            level = WARN
            message = (f'fix; {rejected} sentence(s) with a bad checksum or malformed in the '
                       f'last {self._rejected.window_s:g} s')
        else:
            level, message = OK, 'fix'
        values = {**asdict(counters), **asdict(self._link.counters),
                  'silence_s': f'{silence:.3f}', 'fix_valid': fresh and not self._last_no_fix}
        if self._last_fix is not None:
            values.update(hdop=self._last_fix.hdop, satellites=self._last_fix.satellites,
                          quality=self._last_fix.quality)
        self._diagnostics.publish(self._diagnostics.status(
            'GNSS receiver', level, message, self._port, values))

    def destroy_node(self) -> None:
        self._link.close()
        if self._simulator is not None:
            self._simulator.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    run_node(GnssNode, 'gnss_node',
             (DaqError, RoadWatchError, InvalidParameterValueException), args)


if __name__ == '__main__':
    main()

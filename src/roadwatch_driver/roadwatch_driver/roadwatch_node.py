"""RoadWatch air and pavement temperature driver node (report §3.1).

Reads the sensor's hex frames over RS-232 (pyserial), decodes them and publishes the
readings the plausibility filter accepts as `sensor_msgs/Temperature` in °C: a bounded rate
of change, and agreement of consecutive frames before the pavement crosses the
spot-treatment line (report §3.2) or on start-up. With no accepted reading for
`stale_timeout_s`, NaN is published once per diagnostics period. Bad frames, rejected
readings (by reason), silence and port loss are counted on /diagnostics; a vanished port
is re-opened with backoff.
"""

from __future__ import annotations

from dataclasses import asdict
import math
import time

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Temperature

from roadwatch_driver.errors import RoadWatchError, SerialLinkError
from roadwatch_driver.frame import FrameDecoder
from roadwatch_driver.plausibility import PlausibilityConfig, PlausibilityFilter
from roadwatch_driver.serial_link import SerialLink, SerialLinkConfig
from roadwatch_driver.staleness import FreshnessTracker, RecentGrowth
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node
from snowplow_runtime.units import fahrenheit_to_celsius

PLAUSIBILITY_PARAMETERS = {
    # name: (default, description, range)
    'pavement_on_below_f': (15.0, 'degF; spot-treatment line (report §3.2): crossing it '
                                  'either way needs confirm_frames agreeing frames',
                            (-60.0, 60.0)),
    'max_rate_f_per_min': (10.0, 'degF/min; fastest plausible change of either temperature',
                           (1.0, 60.0)),
    'tolerance_f': (0.5, 'degF; change allowed between two frames on top of the rate '
                         '(resolution and sensor noise)', (0.1, 5.0)),
    'confirm_frames': (3, 'consecutive agreeing frames that confirm a reading on start-up, '
                          'across the line or beyond the rate', (2, 20)),
}
"""Read-only parameters of the plausibility filter."""
CELSIUS_PER_FAHRENHEIT_DEGREE = 5.0 / 9.0


class RoadWatchNode(Node):
    """Publishes air and pavement temperature from a RoadWatch sensor."""

    def __init__(self) -> None:
        super().__init__('roadwatch_node')
        read_only = ParameterDescriptor(read_only=True)
        self.declare_parameter('port', '/dev/ttyUSB0', ParameterDescriptor(
            description='serial device of the RoadWatch sensor', read_only=True))
        self.declare_parameter('baudrate', 9600, ParameterDescriptor(
            description='serial speed, 8N1', read_only=True))
        self.declare_parameter('stale_timeout_s', 3.0, ParameterDescriptor(
            description='s; a reading older than this is invalid', read_only=True))
        self.declare_parameter('poll_period_s', 0.05, ParameterDescriptor(
            description='s between non-blocking reads of the port', read_only=True))
        self.declare_parameter('diagnostics_period_s', 1.0, read_only)
        self.declare_parameter('rejected_window_s', 5.0, ParameterDescriptor(
            description='s; /diagnostics warns while a frame was rejected this recently',
            read_only=True))
        self.declare_parameter('frame_id', 'roadwatch', read_only)
        for name, (default, description, (low, high)) in PLAUSIBILITY_PARAMETERS.items():
            ranges = ({'integer_range': [IntegerRange(from_value=low, to_value=high, step=1)]}
                      if isinstance(default, int) else
                      {'floating_point_range': [FloatingPointRange(from_value=low,
                                                                   to_value=high)]})
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, read_only=True, **ranges))

        self._port = self.get_parameter('port').value
        link_config = SerialLinkConfig(
            port=self._port, baudrate=self.get_parameter('baudrate').value,
            read_timeout_s=0.0)  # never block the executor: the timer polls
        self._link = SerialLink(link_config)
        self._decoder = FrameDecoder()
        self._freshness = FreshnessTracker(self.get_parameter('stale_timeout_s').value)
        value = {name: self.get_parameter(name).value for name in PLAUSIBILITY_PARAMETERS}
        self._plausibility = PlausibilityFilter(PlausibilityConfig(
            max_rate_c_per_s=value['max_rate_f_per_min'] * CELSIUS_PER_FAHRENHEIT_DEGREE / 60,
            tolerance_c=value['tolerance_f'] * CELSIUS_PER_FAHRENHEIT_DEGREE,
            confirm_frames=value['confirm_frames'],
            line_c=fahrenheit_to_celsius(value['pavement_on_below_f']),
            max_gap_s=self._freshness.timeout_s))
        self._rejected = RecentGrowth(self.get_parameter('rejected_window_s').value)
        self._frame_id = self.get_parameter('frame_id').value
        self._started = time.monotonic()
        self._reported_error: str | None = None

        self._air_pub = self.create_publisher(
            Temperature, 'roadwatch/air_temperature', qos_profile_sensor_data)
        self._pavement_pub = self.create_publisher(
            Temperature, 'roadwatch/pavement_temperature', qos_profile_sensor_data)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_timer(self.get_parameter('poll_period_s').value, self._poll)
        self.create_timer(self.get_parameter('diagnostics_period_s').value, self._report)

        try:
            self._link.open()
            self.get_logger().info(f'reading RoadWatch frames from {self._port}')
        except SerialLinkError as error:
            self._log_link_error(str(error))

    def _poll(self) -> None:
        data = self._link.read_available()
        if self._link.last_error and self._link.last_error != self._reported_error:
            self._log_link_error(self._link.last_error)
        elif self._link.connected and self._reported_error is not None:
            self.get_logger().info(f'{self._port} connected again')
            self._reported_error = None
        if not data:
            return
        for reading in self._decoder.feed(data, time.monotonic()):
            if self._plausibility.update(reading) is not None:
                self._freshness.update(reading.receive_time_s)
                self._publish(reading.air_temperature_c, reading.pavement_temperature_c)

    def _publish(self, air_c: float, pavement_c: float) -> None:
        stamp = self.get_clock().now().to_msg()
        for pub, value in ((self._air_pub, air_c), (self._pavement_pub, pavement_c)):
            msg = Temperature(temperature=value, variance=0.0)  # variance 0: unknown
            msg.header.stamp = stamp
            msg.header.frame_id = self._frame_id
            pub.publish(msg)

    def _report(self) -> None:
        now = time.monotonic()
        fresh = self._freshness.is_fresh(now)
        silence = self._freshness.silence_s(now)
        since = silence if math.isfinite(silence) else now - self._started
        if since > self._freshness.timeout_s:
            self._publish(math.nan, math.nan)  # no accepted reading for stale_timeout_s
        plausibility = self._plausibility
        rejected = self._rejected.update(
            now, self._decoder.counters.frames_rejected + plausibility.counters.rejected)
        if not self._link.connected:
            level, message = ERROR, self._link.last_error or 'port closed'
        elif not fresh:
            level, message = ERROR, f'no accepted reading for {since:.1f} s'
            if plausibility.pending:
                message += f' ({plausibility.pending} awaiting confirmation)'
        elif rejected:
            level = WARN
            message = (f'receiving, {rejected} frame(s) rejected in the last '
                       f'{self._rejected.window_s:g} s')
        else:
            level, message = OK, 'receiving'
        values = {**asdict(self._decoder.counters), **asdict(self._link.counters),
                  'frames_rejected': self._decoder.counters.frames_rejected,
                  **{f'readings_{key}': value
                     for key, value in asdict(plausibility.counters).items()},
                  'readings_rejected': plausibility.counters.rejected,
                  'readings_awaiting_confirmation': plausibility.pending,
                  'silence_s': f'{silence:.3f}', 'reading_valid': fresh}
        if (last := plausibility.accepted) is not None:
            values['air_temperature_c'] = f'{last.air_temperature_c:.2f}'
            values['pavement_temperature_c'] = f'{last.pavement_temperature_c:.2f}'
        self._diagnostics.publish(self._diagnostics.status(
            'RoadWatch temperature sensor', level, message, self._port, values))

    def _log_link_error(self, error: str) -> None:
        self._reported_error = error
        self.get_logger().error(f'{error}; retrying')

    def destroy_node(self) -> None:
        self._link.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    run_node(RoadWatchNode, 'roadwatch_node',
             (RoadWatchError, InvalidParameterValueException), args)


if __name__ == '__main__':
    main()

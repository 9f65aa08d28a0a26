"""DAQ driver node: the friction wheel's load cell and accelerometers at 400 Hz.

Publishes `friction_msgs/WheelSamples` batches on `friction_wheel/samples` from one of
four sources (`source` parameter): the built-in simulator (`sim`), a recorded CSV
(`csv`), a rosbag2 (`bag`) or a Sensoray 626 through comedi (`comedi`). Sequence numbers
continue across batches so consumers can count gaps; saturated and non-finite samples
are flagged, never dropped or silently repaired. `/diagnostics` reports the measured
rate, dropped samples and flag counts, and warns of those since its previous report.
`~/zero_offset` (std_srvs/Trigger) re-zeroes the force and acceleration channels from
the last `zero_offset_window_s` of data.

Each sample's speed comes from `speed.source`: the analog channel, the vehicle bus
(`vehicle/twist`, linear.x), GNSS (`gnss/vel`, its horizontal norm) or the vehicle speed
sensor's pulses on a counter (`pulse`: the Sensoray 626's counter through comedi, or one
simulated from the drive; `pulse_speed`). An external speed older than the source's max
age, or missing, makes the samples' speed NaN with FLAG_SPEED_STALE (`SpeedSelector`);
/diagnostics reports the source and the speed's age.

Recorded and simulated sources are paced at `rate_factor` times real time; 0 means as
fast as every subscriber acknowledges (reliable QoS, nothing lost). With
`publish_clock` the node also publishes `/clock`, so the rest of the graph can run on
the data's time (`use_sim_time`), as `ros2 bag play --clock` does.
"""

from __future__ import annotations

from collections import deque
import math
import queue
import threading
import time

from geometry_msgs.msg import TwistStamped
import numpy as np
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from daq_driver.analog_front_end import CHANNELS, ZEROED_CHANNELS, AnalogFrontEnd
from daq_driver.calibration import AdcRange, ChannelCalibration, estimate_zero_offsets
from daq_driver.errors import DaqError
from daq_driver.pulse_speed import ComediPulseCounter, PulseSpeedMeter, SimPulseCounter
from daq_driver.sample_sources import (
    BagSource,
    ComediSource,
    CsvFileSource,
    SampleBlock,
    SampleSource,
    SimSource,
)
from daq_driver.speed_source import SPEED_SOURCES, SpeedSelector, SpeedStamp
from daq_driver.subscriber_gate import SubscriberGate
from friction_msgs.msg import WheelSamples
from snowplow_runtime.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

SOURCES = ('sim', 'csv', 'bag', 'comedi')

DEFAULT_GAINS = {
    'lateral_force': 500.0,      # N/V: ±10 V spans ±5000 N (a 1000 lbf load cell)
    'lateral_accel': 49.033,     # m/s² per V: 0.2 V/g, a ±50 g dual-axis MEMS part
    'vertical_accel': 49.033,    # (the wheel hub sees 30 g on bumps)
    'speed': 4.0,                # m/s per V
}

RELIABLE_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                          reliability=ReliabilityPolicy.RELIABLE)
"""Lossless stream for replay: the publisher waits for every subscriber."""


def _describe(text: str, read_only: bool = True, **ranges) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, read_only=read_only, **ranges)


class DaqNode(Node):
    """Publishes batched friction-wheel samples from the configured source."""

    def __init__(self, **kwargs) -> None:
        super().__init__('daq_node', **kwargs)
        self._declare_parameters()
        p = self.get_parameter
        self._source_name = p('source').value
        if self._source_name not in SOURCES:
            raise DaqError(f"unknown source {self._source_name!r}; use one of {SOURCES}")
        self._batch_size = p('batch_size').value
        self._rate_factor = p('rate_factor').value
        self._publish_clock = p('publish_clock').value
        self._frame_id = p('frame_id').value
        self._front_end = self._build_front_end()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._source = self._open_source()
        self._fs = self._source.sample_rate_hz

        lossless = self._rate_factor == 0.0 or p('reliable').value
        self._min_subscribers = max(1, p('wait_for_subscribers').value)
        self._pub = self.create_publisher(WheelSamples, 'friction_wheel/samples',
                                          RELIABLE_ALL if lossless else qos_profile_sensor_data)
        self._clock_pub = self.create_publisher(Clock, '/clock', 10) \
            if self._publish_clock else None
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_service(Trigger, '~/zero_offset', self._zero_offset)
        self._speed = self._speed_selector()
        self._pulses, self._pulse_meter = self._pulse_counter()
        self._pulse_error = ''
        self._speed_stamp = SpeedStamp(self._speed.source, math.nan, 0.0, False)

        window = round(p('zero_offset_window_s').value * self._fs)
        self._recent_volts: deque[np.ndarray] = deque(maxlen=max(1, window))
        self._sequence = 0
        self._next: SampleBlock | None = None
        self._data_t0: float | None = None
        self._wall_t0 = self._ros_t0 = 0.0  # set by _start_clock at the first sample
        self._ended = False
        self._counts = {'samples': 0, 'dropped_samples': 0, 'saturated_samples': 0,
                        'non_finite_samples': 0, 'speed_stale_samples': 0, 'batches': 0}
        self._reported_counts = dict(self._counts)  # at the previous /diagnostics report
        self._rate_window: deque[tuple[float, int]] = deque(maxlen=64)
        self._hardware_error = ''
        self._gate = SubscriberGate(self._pub.get_subscription_count, self._min_subscribers)

        if self._source.realtime:  # hardware blocks in read(): a thread hands blocks over
            self._blocks: queue.Queue[SampleBlock | Exception] = queue.Queue()
            self._wake = self.create_guard_condition(self._drain_hardware)
            self._reader = threading.Thread(target=self._read_hardware, daemon=True)
            self._running = True
            self._reader.start()
        else:
            self.create_timer(0.002 if self._rate_factor == 0.0 else 0.005, self._pace)
        self.create_timer(p('diagnostics_period_s').value, self._report)
        self.get_logger().info(
            f'{self._source_name} source at {self._fs:g} Hz, batches of {self._batch_size}'
            f' ({1e3 * self._batch_size / self._fs:.1f} ms), rate factor {self._rate_factor:g}')

    # --- parameters -------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        d = self.declare_parameter
        d('source', 'sim', _describe(f'sample source: {", ".join(SOURCES)}'))
        d('sample_rate_hz', 400.0, _describe('Hz, for csv and comedi (sim: the scenario)',
                                             floating_point_range=[FloatingPointRange(
                                                 from_value=1.0, to_value=20000.0)]))
        d('batch_size', 10, _describe('samples per WheelSamples message', integer_range=[
            IntegerRange(from_value=1, to_value=4000)]))
        d('rate_factor', 1.0, _describe(
            'replay speed for sim/csv/bag: 1 = real time, 0 = as fast as subscribers keep up',
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1000.0)]))
        d('reliable', False, _describe('reliable keep-all QoS instead of sensor-data QoS'))
        d('wait_for_subscribers', 1, _describe(
            'at rate_factor 0, start once this many subscribers are matched'))
        d('publish_clock', False, _describe('publish /clock with the data time'))
        d('frame_id', 'friction_wheel', _describe('header frame_id'))
        d('zero_offset_window_s', 2.0, _describe('s of data ~/zero_offset averages'))
        d('speed.source', 'analog', _describe(
            f'speed of the samples: {", ".join(SPEED_SOURCES)} (bus: vehicle/twist, '
            'gnss: gnss/vel)'))
        for name, default, text, (low, high) in (
                ('bus_max_age_s', 0.3, 's; an older bus speed is stale (CCVS1 comes every '
                 '100 ms)', (0.01, 60.0)),
                ('gnss_max_age_s', 1.5, 's; an older GNSS speed is stale (receivers send at '
                 '1-10 Hz)', (0.01, 60.0)),
                ('pulse_max_age_s', 0.5, 's; an older pulse-counter speed (a failed read) is '
                 'stale', (0.01, 60.0)),
                ('pulses_per_m', 5.0, 'vehicle speed sensor pulses per m (pulses per mile / '
                 '1609.344)', (0.01, 1000.0)),
                ('pulse_window_s', 0.25, 's of pulses each speed counts (longer: smoother, '
                 'later)', (0.02, 5.0))):
            d(f'speed.{name}', default, _describe(text, floating_point_range=[
                FloatingPointRange(from_value=low, to_value=high)]))
        d('diagnostics_period_s', 1.0, _describe('s between /diagnostics reports'))
        d('sim.scenario', 'skid_pad_30mph', _describe('scenario name or YAML path'))
        d('sim.seed', -1, _describe('noise seed; -1 = the scenario\'s'))
        d('sim.sensor_offsets_v', [0.0, 0.0, 0.0, 0.0],
          _describe('V, true zero error of the simulated sensors, in channel order'))
        d('csv.path', '', _describe('recorded CSV file'))
        d('bag.path', '', _describe('rosbag2 directory or .mcap file'))
        d('bag.topic', '', _describe('WheelSamples topic in the bag; empty = the only one'))
        d('comedi.device', '/dev/comedi0', _describe('comedi device node'))
        d('comedi.subdevice', 0, _describe('analog input subdevice'))
        d('comedi.channels', [0, 1, 2, 3], _describe(
            f'analog inputs of {", ".join(CHANNELS)}'))
        d('comedi.range_index', 0, _describe('comedi range of the inputs (0: ±10 V)'))
        d('comedi.counter_subdevice', 5, _describe(
            'counter subdevice of the speed pulses (s626: 5)'))
        d('comedi.counter_channel', 0, _describe('counter channel of the speed pulses'))
        for channel in CHANNELS:
            d(f'calibration.{channel}.gain', DEFAULT_GAINS[channel], _describe(
                'SI units per volt: si = gain * (volts - offset_v)', read_only=False))
            d(f'calibration.{channel}.offset_v', 0.0, _describe(
                'V, zero offset (set by ~/zero_offset)', read_only=False))

    def _calibrations(self, overrides: dict[str, float] | None = None
                      ) -> tuple[ChannelCalibration, ...]:
        values = {name: self.get_parameter(name).value for name in
                  (f'calibration.{c}.{k}' for c in CHANNELS for k in ('gain', 'offset_v'))}
        values.update(overrides or {})
        return tuple(ChannelCalibration(c, values[f'calibration.{c}.gain'],
                                        values[f'calibration.{c}.offset_v'])
                     for c in CHANNELS)

    def _build_front_end(self, overrides: dict[str, float] | None = None) -> AnalogFrontEnd:
        external_speed = self.get_parameter('speed.source').value != 'analog'
        return AnalogFrontEnd(self._calibrations(overrides), AdcRange(),
                              frozenset({'speed'}) if external_speed else frozenset())

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changed = {p.name: p.value for p in params if p.name.startswith('calibration.')}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            front_end = self._build_front_end(changed)
        except DaqError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._front_end = front_end
        source = getattr(self, '_source', None)
        if source is not None and hasattr(source, 'front_end'):
            source.front_end = AnalogFrontEnd(front_end.calibrations, source.front_end.adc,
                                              front_end.unflagged)
        return SetParametersResult(successful=True)

    def _open_source(self) -> SampleSource:
        p = self.get_parameter
        name = self._source_name
        if name == 'sim':
            seed = p('sim.seed').value
            return SimSource(p('sim.scenario').value, None if seed < 0 else seed,
                             self._front_end, tuple(p('sim.sensor_offsets_v').value))
        if name == 'csv':
            if not p('csv.path').value:
                raise DaqError('source csv needs the csv.path parameter')
            return CsvFileSource(p('csv.path').value, self._batch_size,
                                 p('sample_rate_hz').value)
        if name == 'bag':
            if not p('bag.path').value:
                raise DaqError('source bag needs the bag.path parameter')
            return BagSource(p('bag.path').value, p('bag.topic').value)
        return ComediSource(p('comedi.device').value, p('comedi.subdevice').value,
                            tuple(p('comedi.channels').value), p('comedi.range_index').value,
                            p('sample_rate_hz').value, self._front_end.calibrations,
                            self._front_end.unflagged)

    def _speed_selector(self) -> SpeedSelector:
        source = self.get_parameter('speed.source').value
        external = source != 'analog'
        selector = SpeedSelector(source, self.get_parameter(
            f'speed.{source}_max_age_s').value if external else 1.0)
        if source not in ('bus', 'gnss'):
            return selector
        topic = 'vehicle/twist' if source == 'bus' else 'gnss/vel'

        def take(msg: TwistStamped) -> None:
            linear = msg.twist.linear
            speed = linear.x if source == 'bus' else math.hypot(linear.x, linear.y)
            selector.update(speed, time.monotonic())

        self.create_subscription(TwistStamped, topic, take, qos_profile_sensor_data)
        return selector

    def _pulse_counter(self) -> tuple[SimPulseCounter | ComediPulseCounter | None,
                                      PulseSpeedMeter | None]:
        """The speed pulse counter of `speed.source` pulse: simulated with the sim source,
        the board's with comedi."""
        p = self.get_parameter
        if p('speed.source').value != 'pulse':
            return None, None
        meter = PulseSpeedMeter(p('speed.pulses_per_m').value, p('speed.pulse_window_s').value)
        if self._source_name == 'sim':
            return SimPulseCounter(p('speed.pulses_per_m').value), meter
        if self._source_name == 'comedi':
            return ComediPulseCounter(p('comedi.device').value,
                                      p('comedi.counter_subdevice').value,
                                      p('comedi.counter_channel').value), meter
        raise DaqError(f'speed.source pulse needs the sim or comedi source, not '
                       f'{self._source_name} (a recording carries its own speed)')

    def _count_pulses(self, block: SampleBlock) -> None:
        """Read the pulse counter at the end of `block` and hand its speed over."""
        try:
            count, at_s = self._pulses.read(block)
        except DaqError as error:  # no speed: it goes stale after speed.pulse_max_age_s
            self._pulse_error = str(error)
            return
        self._pulse_error = ''
        speed = self._pulse_meter.add(count, at_s)
        if math.isfinite(speed):
            self._speed.update(speed, time.monotonic())

    # --- streaming --------------------------------------------------------------------
    def _pace(self) -> None:
        """Publish every block that is due (data time / rate_factor), or at rate 0 as fast
        as the reliable keep-all stream lets us."""
        for _ in range(400 if self._rate_factor == 0.0 else 64):  # bounded work per tick
            if self._next is None and not self._ended:
                self._next = self._source.read(self._batch_size)
                if self._next is None:
                    self._ended = True
                    self.get_logger().info(f'end of {self._source_name} data after '
                                           f'{self._counts["samples"]} samples')
            block = self._next
            if block is None:
                return
            if self._data_t0 is None:
                # A recording (and any replay at rate 0) starts once someone listens, so
                # its first samples are not sent to nobody.
                recorded = self._source_name in ('csv', 'bag') or self._rate_factor == 0.0
                if recorded and not self._gate.is_open():
                    return
                self._start_clock(block, acquired=False)
            if self._rate_factor != 0.0:  # at 0, reliable keep-all QoS holds every sample
                # until each subscriber has it and blocks the publisher when one lags
                due = self._wall_t0 + (block.time_s[-1] - self._data_t0) / self._rate_factor
                if time.monotonic() < due:
                    return
            self._next = None
            self._publish(block)

    def _start_clock(self, block: SampleBlock, acquired: bool) -> None:
        """Anchor data time to the wall and ROS clocks at the first sample; the stamps
        then follow the data's own timing. A paced source's first sample is "acquired"
        now; a hardware block has already been acquired, its last sample just now."""
        self._data_t0 = float(block.time_s[0])
        self._wall_t0 = time.monotonic()
        already = block.time_s[-1] - block.time_s[0] if acquired else 0.0
        self._ros_t0 = self.get_clock().now().nanoseconds * 1e-9 - already

    def _read_hardware(self) -> None:
        while self._running:
            try:
                self._blocks.put(self._source.read(self._batch_size))
            except Exception as error:  # handed to the executor thread, which reports it
                self._blocks.put(error)
                return
            self._wake.trigger()

    def _drain_hardware(self) -> None:
        while not self._blocks.empty():
            item = self._blocks.get_nowait()
            if isinstance(item, Exception):
                self._hardware_error = str(item)
                self.get_logger().error(f'acquisition stopped: {item}')
            elif item is not None:
                if self._data_t0 is None:
                    self._start_clock(item, acquired=True)
                self._publish(item)

    def _publish(self, block: SampleBlock) -> None:
        n = len(block)
        if block.first_sequence is not None:
            self._sequence = block.first_sequence
        else:
            self._sequence += block.dropped_before
        scale = 1.0 if self._publish_clock or self._rate_factor == 0.0 else self._rate_factor
        stamp_s = self._ros_t0 + (block.time_s[0] - self._data_t0) / scale
        if self._pulses is not None:
            self._count_pulses(block)
        speed, flags, self._speed_stamp = self._speed.stamp(
            block.speed_mps, block.flags.astype(np.uint8), time.monotonic())
        msg = WheelSamples(
            first_sequence=self._sequence, sample_rate=float(self._fs),
            lateral_force=block.lateral_force_n, lateral_acceleration=block.lateral_accel_mps2,
            vertical_acceleration=block.vertical_accel_mps2, speed=speed,
            flags=flags.tobytes(), dropped_samples=block.dropped_before)
        msg.header.stamp = Time(nanoseconds=round(stamp_s * 1e9)).to_msg()
        msg.header.frame_id = self._frame_id
        self._pub.publish(msg)
        if self._clock_pub is not None:
            last = stamp_s + (n - 1) / self._fs
            self._clock_pub.publish(Clock(clock=Time(nanoseconds=round(last * 1e9)).to_msg()))
        self._sequence += n
        if block.volts is not None:
            self._recent_volts.extend(block.volts)
        c = self._counts
        c['samples'] += n
        c['batches'] += 1
        c['dropped_samples'] += block.dropped_before
        c['saturated_samples'] += int(np.count_nonzero(block.flags & WheelSamples.FLAG_SATURATED))
        c['non_finite_samples'] += int(np.count_nonzero(
            block.flags & WheelSamples.FLAG_NON_FINITE))
        c['speed_stale_samples'] = self._speed.stale_samples
        self._rate_window.append((time.monotonic(), c['samples']))

    # --- zero offset ------------------------------------------------------------------
    def _zero_offset(self, _request: Trigger.Request, response: Trigger.Response
                     ) -> Trigger.Response:
        if not self._recent_volts:
            response.success = False
            response.message = (f'the {self._source_name} source has no ADC volts: zero '
                                'offsets apply to the sim and comedi sources')
            return response
        volts = np.array(self._recent_volts)
        zeroed = [CHANNELS.index(c) for c in ZEROED_CHANNELS]
        calibrations = [self._front_end.calibrations[i] for i in zeroed]
        try:
            offsets = estimate_zero_offsets(volts[:, zeroed], calibrations)
        except DaqError as error:
            response.success, response.message = False, str(error)
            return response
        params = [Parameter(f'calibration.{c}.offset_v', value=o)
                  for c, o in zip(ZEROED_CHANNELS, offsets, strict=True)]
        result = self.set_parameters_atomically(params)
        response.success = result.successful
        response.message = ', '.join(f'{c} {o:+.5f} V' for c, o in
                                     zip(ZEROED_CHANNELS, offsets, strict=True)) \
            if result.successful else result.reason
        return response

    # --- health -----------------------------------------------------------------------
    def _measured_rate(self) -> float:
        if len(self._rate_window) < 2:
            return 0.0
        (t0, n0), (t1, n1) = self._rate_window[0], self._rate_window[-1]
        return (n1 - n0) / (t1 - t0) if t1 > t0 else 0.0

    def _report(self) -> None:
        c = self._counts
        recent = {key.replace('_', ' '): c[key] - self._reported_counts[key]
                  for key in ('saturated_samples', 'non_finite_samples', 'dropped_samples',
                              'speed_stale_samples')}
        self._reported_counts = dict(c)
        if self._hardware_error:
            level, message = ERROR, self._hardware_error
        elif any(recent.values()):
            level = WARN
            message = ', '.join(f'{n} {what}' for what, n in recent.items() if n) \
                + ' since the last report'
        elif self._ended:
            level, message = OK, 'end of recorded data'
        else:
            level, message = OK, 'acquiring'
        speed = self._speed_stamp
        values = {**c, 'measured_rate_hz': f'{self._measured_rate():.1f}',
                  'nominal_rate_hz': self._fs, 'next_sequence': self._sequence,
                  'source': self._source_name, 'speed_source': speed.source,
                  'speed_age_s': f'{speed.age_s:.3f}', 'speed_stale': speed.stale,
                  **({'pulse_counter_error': self._pulse_error} if self._pulses else {})}
        self._diagnostics.publish(self._diagnostics.status(
            'friction wheel DAQ', level, message, self._hardware_id(), values))

    def _hardware_id(self) -> str:
        p = self.get_parameter
        return {'sim': f'sim:{p("sim.scenario").value}', 'csv': p('csv.path').value,
                'bag': p('bag.path').value, 'comedi': p('comedi.device').value
                }[self._source_name]

    def destroy_node(self) -> None:
        self._running = False
        self._source.close()
        if self._pulses is not None:
            self._pulses.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    run_node(DaqNode, 'daq_node', (DaqError,), args)


if __name__ == '__main__':
    main()

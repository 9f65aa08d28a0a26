"""fleet_link_node: the truck's link to the fleet's friction map over Zenoh.

Every segment of `treatment/segment` is queued on disk (`fleet.outbox`) and sent to the
district under `fleet/<agency>/<truck>/segments/<shift>/<seq>` until the district confirms
it stored it (`fleet.uplink`). Off by default, the pre-treatment hint asks the map for the
fleet's recent low-friction segments near the truck's fix and publishes those of other
trucks on `fleet/low_friction_ahead`.
"""

from __future__ import annotations

import math
from pathlib import Path
import socket
import threading
import time

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import NavSatFix, NavSatStatus

from applicator_control.errors import ApplicatorControlError, ConfigurationError
from applicator_control.fleet.map_service import query_near
from applicator_control.fleet.outbox import Outbox
from applicator_control.fleet.segment_codec import FleetFormatError, FleetSegment, check_name
from applicator_control.fleet.uplink import Uplink
from applicator_control.fleet.zenoh_config import (
    FleetConfigError,
    client_config,
    read_credentials,
    zenoh_config,
)
from applicator_control.qos import HINT_QOS
from applicator_control.treatment_logger_node import SEGMENT_QOS
from friction_msgs.msg import TreatmentSegment
from snowplow_runtime.diagnostics import OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import run_node

HINT_PARAMETERS = {
    'hint_radius_m': (500.0, 'm around the fix asked of the map', (10.0, 50000.0)),
    'hint_max_age_s': (1800.0, 's; older reports are not hinted', (1.0, 86400.0)),
    'hint_mu_below': (0.6, 'friction below which a report is hinted', (0.0, 2.0)),
    'hint_period_s': (5.0, 's between map queries', (0.5, 600.0)),
}


def fleet_segment(msg: TreatmentSegment, agency: str, truck: str) -> FleetSegment:
    """The fleet record of a segment message (seq assigned by the outbox)."""
    def seconds(stamp) -> float:
        return Time.from_msg(stamp).nanoseconds * 1e-9
    return FleetSegment(
        agency=agency, truck=truck, shift=msg.shift, seq=0, segment_id=msg.segment_id,
        start_time=seconds(msg.start_time), end_time=seconds(msg.end_time),
        start_distance=msg.start_distance, length=msg.length, speed=msg.speed,
        latitude=tuple(msg.latitude), longitude=tuple(msg.longitude), mu_mean=msg.mu_mean,
        mu_min=msg.mu_min, mu_valid_share=msg.mu_valid_share, decision=msg.decision,
        pavement_temperature=msg.pavement_temperature, air_temperature=msg.air_temperature,
        applicator_on=msg.applicator_on, time_on=msg.time_on,
        treated_length=msg.treated_length, material=msg.material,
        rate_lb_per_lane_mile=msg.rate_lb_per_lane_mile,
        material_placed=msg.material_placed, flags=msg.flags)


def hint_message(s: FleetSegment) -> TreatmentSegment:
    """A hinted segment as a TreatmentSegment; `shift` reads `<truck>/<shift>`."""
    def stamp(seconds: float):
        return Time(nanoseconds=round(seconds * 1e9)).to_msg()
    msg = TreatmentSegment(
        segment_id=s.seq, shift=f'{s.truck}/{s.shift}', start_time=stamp(s.start_time),
        end_time=stamp(s.end_time), start_distance=s.start_distance, length=s.length,
        speed=s.speed, latitude=list(s.latitude), longitude=list(s.longitude),
        mu_mean=s.mu_mean, mu_min=s.mu_min, mu_valid_share=s.mu_valid_share,
        decision=s.decision, pavement_temperature=s.pavement_temperature,
        air_temperature=s.air_temperature, applicator_on=s.applicator_on, time_on=s.time_on,
        treated_length=s.treated_length, material=s.material,
        rate_lb_per_lane_mile=s.rate_lb_per_lane_mile, material_placed=s.material_placed,
        flags=s.flags)
    msg.header.stamp = stamp(s.end_time)
    return msg


class FleetLinkNode(Node):
    """Forwards the treatment record to the district; optionally hints what others found."""

    def __init__(self) -> None:
        super().__init__('fleet_link_node')

        def text(name: str, default: str, description: str) -> str:
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, read_only=True))
            return self.get_parameter(name).value
        agency = text('agency', 'district', 'agency name, a key chunk of fleet/<agency>/...')
        truck = text('truck', '', 'this truck\'s name (its Zenoh user); empty: the host name') \
            or socket.gethostname().split('.')[0]
        router = text('router', 'tcp/127.0.0.1:7447', 'Zenoh endpoint of the district router')
        outbox = text('outbox_file', '', 'SQLite queue of unsent segments; empty: '
                      '~/.ros/fleet_outbox.sqlite')
        credentials = text('credentials_file', '', 'user:password file holding this '
                           'truck\'s line; empty: no authentication')
        self.declare_parameter('ack_timeout_s', 2.0, ParameterDescriptor(
            description='s to wait for the district to confirm a segment', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=60.0)]))
        self.declare_parameter('hint_enabled', False, ParameterDescriptor(
            description='publish the fleet\'s low-friction reports near the truck'))
        for name, (default, description, bounds) in HINT_PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, floating_point_range=[
                    FloatingPointRange(from_value=bounds[0], to_value=bounds[1])]))
        try:
            self.agency = check_name('agency', agency)
            self.truck = check_name('truck', truck)
            password = read_credentials(Path(credentials))[truck] if credentials else None
        except (FleetFormatError, FleetConfigError, OSError) as error:
            raise ConfigurationError(f'fleet_link_node: {error}') from None
        except KeyError:
            raise ConfigurationError(f'{credentials} has no line for truck {truck}') from None

        import zenoh
        self._session = zenoh.open(zenoh_config(client_config(
            [router], truck if password is not None else None, password)))
        self._outbox = Outbox(outbox or Path.home() / '.ros' / 'fleet_outbox.sqlite')
        self._uplink = Uplink(self._session, self._outbox, ack_timeout_s=self.get_parameter(
            'ack_timeout_s').value)
        self._uplink.start()
        self._fix: tuple[float, float] | None = None
        self._hinted: set[tuple[str, str, int]] = set()
        self._hint_busy = threading.Lock()
        self._hint_pub = self.create_publisher(TreatmentSegment, 'fleet/low_friction_ahead',
                                               HINT_QOS)
        self.create_subscription(TreatmentSegment, 'treatment/segment', self._on_segment,
                                 SEGMENT_QOS)
        self.create_subscription(NavSatFix, 'gnss/fix', self._on_fix, qos_profile_sensor_data)
        self._hint_timer = self.create_timer(self.get_parameter('hint_period_s').value,
                                             self._ask_map)
        self.add_on_set_parameters_callback(self._on_set)
        self._diagnostics = DiagnosticsPublisher(self)
        self.create_timer(1.0, self._report)
        self.get_logger().info(f'fleet link of {agency}/{truck} to {router}, '
                               f'{len(self._outbox)} segments queued')

    def _on_set(self, params) -> SetParametersResult:
        for p in params:
            if p.name == 'hint_period_s':
                self._hint_timer.timer_period_ns = int(p.value * 1e9)
        return SetParametersResult(successful=True)

    def _on_segment(self, msg: TreatmentSegment) -> None:
        try:
            self._uplink.queue(fleet_segment(msg, self.agency, self.truck))
        except FleetFormatError as error:
            self.get_logger().error(f'segment {msg.segment_id} not shared: {error}')

    def _on_fix(self, msg: NavSatFix) -> None:
        if msg.status.status >= NavSatStatus.STATUS_FIX and math.isfinite(msg.latitude):
            self._fix = (msg.latitude, msg.longitude)

    def _ask_map(self) -> None:
        if not self.get_parameter('hint_enabled').value or self._fix is None:
            return
        if not self._hint_busy.acquire(blocking=False):
            return
        p = {n: self.get_parameter(n).value for n in HINT_PARAMETERS}
        threading.Thread(target=self._query_hints, args=(self._fix, p), daemon=True).start()

    def _query_hints(self, fix: tuple[float, float], p: dict[str, float]) -> None:
        """Off the executor: a map query waits up to its timeout."""
        try:
            found = query_near(self._session, self.agency, fix[0], fix[1], p['hint_radius_m'],
                               time.time() - p['hint_max_age_s'], p['hint_mu_below'])
            for s in found or []:
                ident = (s.truck, s.shift, s.seq)
                if s.truck != self.truck and ident not in self._hinted:
                    self._hinted.add(ident)
                    self._hint_pub.publish(hint_message(s))
        finally:
            self._hint_busy.release()

    def _report(self) -> None:
        queued = len(self._outbox)
        level = OK if self._uplink.link_up or queued == 0 else WARN
        message = 'link up' if self._uplink.link_up else 'district not answering, queuing'
        self._diagnostics.publish(self._diagnostics.status(
            'fleet link', level, message, f'{self.agency}/{self.truck}', {
                'queued': queued, 'sent': self._uplink.sent,
                'send_failures': self._uplink.failures,
                'hinted': len(self._hinted)}))

    def close(self) -> None:
        self._uplink.stop()
        self._session.close()
        self._outbox.close()


def main(args: list[str] | None = None) -> None:
    run_node(FleetLinkNode, 'fleet_link_node', (ApplicatorControlError,), args,
             cleanup=FleetLinkNode.close)


if __name__ == '__main__':
    main()

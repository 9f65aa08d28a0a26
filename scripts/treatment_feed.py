"""Feed treatment_logger_node over DDS: a simulated drive's inputs, or a GNSS stand-in.

`DriveFeed` publishes the inputs of a `TreatmentDrive` (friction estimates, decisions,
temperatures, commands, relay states and fixes) as the graph would, from a TopicProbe;
the tests and the CPU benchmark use it. `RouteFix` stands in for a GNSS receiver: it
integrates the wheel's sampled speed and publishes `gnss/fix` along a `SimulatedRoute`,
stamped with the sample time. `TreatmentLogger` runs the logger beside a graph, with it or
with a gnss_node's fixes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
import time

from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import NavSatFix, NavSatStatus, Temperature

from applicator_control.treatment_logger_node import INPUT_QOS, STATE_INPUT_QOS
from applicator_control.treatment_record.simulated_drive import Event, SimulatedRoute
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    WheelSamples,
)

from node_processes import NodeProcess, interrupt, start, wait_until
from topic_probe import TopicProbe

DECISION_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
TOPICS = {
    # event kind: (topic, type, QoS)
    'samples': ('/friction/estimate', FrictionEstimate, INPUT_QOS),
    'decision': ('/friction/decision', FrictionDecision, DECISION_QOS),
    'pavement': ('/roadwatch/pavement_temperature', Temperature, qos_profile_sensor_data),
    'air': ('/roadwatch/air_temperature', Temperature, qos_profile_sensor_data),
    'command': ('/applicator/command', ApplicationCommand, INPUT_QOS),
    'relay': ('/applicator/state', ApplicatorState, STATE_INPUT_QOS),
    'fix': ('/gnss/fix', NavSatFix, qos_profile_sensor_data),
}
# deeper than the graph's publishers offer: the feed runs faster than real time
INPUT_LEAD_S = 0.5
"""s of data time the stamped inputs are sent ahead of the samples they apply to, so
that arrival order across topics does not matter when a drive is sent faster than real
time."""


def message(event: Event) -> object:
    """The ROS message of one simulated input."""
    v = event.values
    if event.kind == 'samples':
        n = len(v['mu'])
        msg = FrictionEstimate(first_sequence=v['first_sequence'], sample_rate=v['sample_rate'],
                               mu=v['mu'], mu_stddev=[0.01] * n, filtered_force=[0.0] * n,
                               valid=v['valid'], speed=v['speed'], normal_force=1500.0)
    elif event.kind == 'decision':
        msg = FrictionDecision(decision=int(v['decision']))
    elif event.kind in ('pavement', 'air'):
        msg = Temperature(temperature=v['celsius'])
    elif event.kind == 'command':
        msg = ApplicationCommand(apply=v['apply'], material=v['material'],
                                 rate_lb_per_lane_mile=v['rate'])
    elif event.kind == 'relay':
        msg = ApplicatorState(
            output=ApplicatorState.OUTPUT_ON if v['on'] else ApplicatorState.OUTPUT_OFF,
            applicator_on=v['on'], relay_output=not v['on'], backend='sim')
    else:
        msg = NavSatFix(latitude=v['latitude'], longitude=v['longitude'], altitude=250.0,
                        status=NavSatStatus(status=NavSatStatus.STATUS_FIX,
                                            service=NavSatStatus.SERVICE_GPS))
    msg.header.stamp = Time(nanoseconds=round(event.stamp * 1e9)).to_msg()
    return msg


def feed_order(events: Iterable[Event]) -> list[Event]:
    """The events in sending order: stamped inputs `INPUT_LEAD_S` ahead of the samples."""
    return sorted(events, key=lambda e: e.stamp + (INPUT_LEAD_S if e.kind == 'samples'
                                                   else 0.0))


class DriveFeed:
    """Publishers of every logger input on a probe."""

    def __init__(self, probe: TopicProbe) -> None:
        self._node = probe.node
        self._publishers = {kind: probe.publisher(topic, msg_type, qos)
                            for kind, (topic, msg_type, qos) in TOPICS.items()}

    def readers(self) -> set[bytes]:
        """The subscriptions to the inputs that the graph knows (by endpoint id)."""
        return {bytes(info.endpoint_gid) for topic, _, _ in TOPICS.values()
                for info in self._node.get_subscriptions_info_by_topic(topic)}

    def matched(self, besides: set[bytes] = frozenset()) -> bool:
        """Every input has a subscriber other than `besides` (say, of a killed logger,
        which discovery still lists until its lease runs out)."""
        return all(p.get_subscription_count() > 0 for p in self._publishers.values()) and \
            all(any(bytes(info.endpoint_gid) not in besides
                    for info in self._node.get_subscriptions_info_by_topic(topic))
                for topic, _, _ in TOPICS.values())

    def publish(self, event: Event) -> None:
        self._publishers[event.kind].publish(message(event))

    def send(self, events: Iterable[Event], speedup: float,
             stop: Callable[[], bool] = lambda: False) -> int:
        """Publish `events` (in `feed_order`) paced at `speedup` × their data time;
        returns how many were sent before `stop()`."""
        ordered = feed_order(events)
        if not ordered:
            return 0
        start_data, start_wall = ordered[0].stamp, time.monotonic()
        for sent, event in enumerate(ordered):
            if stop():
                return sent
            due = start_wall + (event.stamp - start_data) / speedup
            delay = due - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            self.publish(event)
        return len(ordered)


class RouteFix:
    """gnss/fix at `rate_hz` of data time along `route`, from the wheel's sampled speed."""

    def __init__(self, probe: TopicProbe, route: SimulatedRoute | None = None,
                 rate_hz: float = 5.0) -> None:
        self._route = route or SimulatedRoute()
        self._period = 1.0 / rate_hz
        self._distance = 0.0
        self._last: float | None = None
        self._next = 0.0
        self._publisher = probe.publisher('/gnss/fix', NavSatFix, qos_profile_sensor_data)
        probe.node.create_subscription(WheelSamples, '/friction_wheel/samples', self._on_samples,
                                       qos_profile_sensor_data)

    def _on_samples(self, msg: WheelSamples) -> None:
        t0 = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        for i, speed in enumerate(msg.speed):
            t = t0 + i / msg.sample_rate
            if self._last is not None and t > self._last and speed == speed:  # not NaN
                self._distance += speed * (t - self._last)
            self._last = t
            if t >= self._next:
                self._next = t + self._period
                lat, lon = self._route.position(self._distance)
                fix = NavSatFix(latitude=lat, longitude=lon, altitude=250.0,
                                status=NavSatStatus(status=NavSatStatus.STATUS_FIX,
                                                    service=NavSatStatus.SERVICE_GPS))
                fix.header.stamp = Time(nanoseconds=round(t * 1e9)).to_msg()
                fix.header.frame_id = 'gnss'
                self._publisher.publish(fix)


class TreatmentLogger:
    """treatment_logger_node writing a fresh `record`, with the GNSS stand-in unless
    `route_fix` is False (a gnss_node gives the fixes); a context manager: leaving stops it
    (SIGINT: it writes its open segment) and keeps its exit."""

    def __init__(self, record: Path, route_fix: bool = True) -> None:
        self.record = record
        self._route_fix = route_fix
        self.exit: tuple[int, str] | None = None
        self._probe: TopicProbe | None = None
        self._proc: NodeProcess | None = None

    def __enter__(self) -> TreatmentLogger:
        self.record.parent.mkdir(parents=True, exist_ok=True)
        self.record.unlink(missing_ok=True)  # a new drive, not a restart of the last one
        self._probe = TopicProbe('gnss_stand_in')
        if self._route_fix:
            RouteFix(self._probe)
        self._proc = start('applicator_control', 'treatment_logger_node', '--ros-args',
                           '-p', f'record_file:={self.record}')
        return self

    def joined(self) -> bool:
        """Whether the logger is up, subscribed to every input (its node joins the graph
        before it has opened the record and subscribed), or has already exited."""
        graph = self._probe.node
        return self._proc.poll() is not None or all(
            any(info.node_name == 'treatment_logger_node'
                for info in graph.get_subscriptions_info_by_topic(topic))
            for topic, _, _ in TOPICS.values())

    def __exit__(self, *exc: object) -> None:
        try:
            if self._proc is not None:
                wait_until(self.joined, 30)
                self.exit = interrupt(self._proc)
        finally:
            if self._probe is not None:
                self._probe.close()

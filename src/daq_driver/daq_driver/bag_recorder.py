"""Record the snowplow graph's topics to a rosbag2 MCAP bag, as `ros2 bag record` would.

    ros2 run daq_driver record --ros-args -p output:=run_bag [-p topics:="[/a, /b]"]
                                          [-p duration_s:=60.0]

Parameters:
  output              bag directory to create (default rosbag2_YYYY_MM_DD-HH_MM_SS)
  topics              topics to record (default: every topic of the snowplow graph);
                      an empty list, `topics:=[]`, records every visible topic
  duration_s          s of wall time after which to stop; 0 = until Ctrl-C or SIGTERM
  discovery_period_s  s between looks at the graph for new topics and publishers

Messages are written exactly as received (serialized CDR, `raw=True`), stamped with the
node's clock on arrival, so `use_sim_time` gives the data's time. Each topic is
subscribed once its first publisher is seen, with QoS matched to the publishers (best
effort if any of them is, transient-local if all are, so latched state is captured),
and subscribed again with weaker QoS if a later publisher needs it. The offered profiles
and the message definitions (friction_msgs from the installed .msg files, the rest from
Jazzy) are stored in the bag, which `ros2 bag info` and `ros2 bag play` on a Jazzy
install read. SIGINT and SIGTERM close the bag cleanly.
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
import sys
import time

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription
from rclpy.utilities import remove_ros_args
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer

from daq_driver.bag_io import BagError, friction_typestore, matching_qos, message_class
from snowplow_runtime.node_main import run_node, spin_until_signal

GRAPH_TOPICS = (
    '/friction_wheel/samples', '/friction_wheel/compensated', '/friction/estimate',
    '/friction/surface_event', '/friction/decision', '/roadwatch/air_temperature',
    '/roadwatch/pavement_temperature', '/applicator/command', '/applicator/state',
    '/diagnostics', '/clock', '/piezo/voltage', '/piezo/slip_angle',
)
"""Every topic of the snowplow graph: what is recorded by default."""

QUEUE_DEPTH = 1000
"""Messages each subscription buffers (25 s of 400 Hz samples in batches of 10)."""


def bag_qos(profile: QoSProfile) -> Qos:
    """An rclpy QoS profile as rosbags stores it in the bag's offered_qos_profiles."""
    def span(duration: Duration) -> QosTime:
        return QosTime(*divmod(duration.nanoseconds, 10**9))

    return Qos(QosHistory(profile.history.value), profile.depth,
               QosReliability(profile.reliability.value),
               QosDurability(profile.durability.value), span(profile.deadline),
               span(profile.lifespan), QosLiveliness(profile.liveliness.value),
               span(profile.liveliness_lease_duration),
               profile.avoid_ros_namespace_conventions)


def describe(qos: QoSProfile) -> str:
    """The matched policies of a subscription, e.g. 'best_effort, volatile'."""
    return f'{qos.reliability.name.lower()}, {qos.durability.name.lower()}'


def is_hidden(topic: str) -> bool:
    """A ROS hidden topic: a name component starting with an underscore."""
    return any(part.startswith('_') for part in topic.split('/'))


def default_output(now: datetime) -> str:
    """The bag name `ros2 bag record` picks: rosbag2_YYYY_MM_DD-HH_MM_SS."""
    return now.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')


@dataclass
class Recording:
    """A recorded topic: its subscription and what it takes to subscribe again."""

    msg_class: type
    write: Callable[[bytes], None]
    qos: QoSProfile
    subscription: Subscription


class BagRecorder(Node):
    """Subscribes to the selected topics as their publishers appear and writes every
    message, serialized, to an MCAP bag."""

    def __init__(self, **kwargs) -> None:
        super().__init__('bag_recorder', **kwargs)
        try:
            self._declare_parameters()
        except ParameterException as error:
            raise BagError(f'bad parameter: {error}') from None
        p = self.get_parameter
        self._output = Path(p('output').value or default_output(datetime.now()))
        topics = self.get_parameter_or('topics', Parameter('topics', value=[])).value
        self._wanted = set(topics or ())  # `topics:=[]` leaves it unset: every topic
        duration = p('duration_s').value
        self._deadline = time.monotonic() + duration if duration > 0.0 else None
        self._store = friction_typestore()
        try:
            self._writer = Writer(self._output, version=9, storage_plugin=StoragePlugin.MCAP)
            self._writer.open()
        except Exception as error:  # WriterError, or an OSError for the directory
            raise BagError(f'cannot create bag {self._output}: {error}') from None
        self._recordings: dict[str, Recording] = {}
        self._skipped: set[str] = set()
        self._counts: Counter[str] = Counter()
        self.create_timer(p('discovery_period_s').value, self._discover)
        self._discover()
        selection = ', '.join(sorted(self._wanted)) if self._wanted else 'every topic'
        self.get_logger().info(f'recording {selection} to {self._output}')

    def _declare_parameters(self) -> None:
        d = self.declare_parameter
        d('output', '', ParameterDescriptor(
            description='bag directory to create; empty = rosbag2_YYYY_MM_DD-HH_MM_SS',
            read_only=True))
        d('topics', list(GRAPH_TOPICS), ParameterDescriptor(
            description='topics to record; [] = every visible topic', read_only=True))
        d('duration_s', 0.0, ParameterDescriptor(
            description='s of wall time to record; 0 = until Ctrl-C', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1e6)]))
        d('discovery_period_s', 0.2, ParameterDescriptor(
            description='s between looks at the graph for new topics', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=10.0)]))

    @property
    def done(self) -> bool:
        """True once `duration_s` has passed."""
        return self._deadline is not None and time.monotonic() >= self._deadline

    def _discover(self) -> None:
        """Subscribe to every selected topic that has gained a publisher; relax the QoS of
        a recorded topic when a publisher it cannot match appears."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self._skipped or not self._selected(topic):
                continue
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)]
            if not offered:  # QoS can only be matched once a publisher is known
                continue
            if topic in self._recordings:
                self._relax(topic, offered)
            else:
                self._record(topic, types, offered)

    def _selected(self, topic: str) -> bool:
        return topic in self._wanted if self._wanted else not is_hidden(topic)

    def _record(self, topic: str, types: list[str], offered: list[QoSProfile]) -> None:
        if len(types) != 1:
            self._skip(topic, f'it has several types: {", ".join(types)}')
            return
        msgtype = types[0]
        if msgtype not in self._store.types:
            self._skip(topic, f'{msgtype} has no message definition here')
            return
        try:
            msg_class = message_class(msgtype)
        except BagError as error:
            self._skip(topic, str(error))
            return
        connection = self._writer.add_connection(
            topic, msgtype, typestore=self._store,
            offered_qos_profiles=[bag_qos(q) for q in offered])

        def write(raw: bytes) -> None:
            self._writer.write(connection, self.get_clock().now().nanoseconds, raw)
            self._counts[topic] += 1

        qos = matching_qos(offered, QUEUE_DEPTH)
        self._recordings[topic] = Recording(
            msg_class, write, qos, self.create_subscription(msg_class, topic, write, qos,
                                                            raw=True))
        self.get_logger().info(f'recording {topic} ({msgtype}, {describe(qos)})')

    def _relax(self, topic: str, offered: list[QoSProfile]) -> None:
        """Re-subscribe with weaker QoS (best effort, volatile) if a new publisher needs it;
        never stronger again, so transient-local history is not received twice."""
        recording = self._recordings[topic]
        qos = matching_qos([recording.qos, *offered], QUEUE_DEPTH)
        if qos == recording.qos:
            return
        self.destroy_subscription(recording.subscription)
        recording.qos = qos
        recording.subscription = self.create_subscription(
            recording.msg_class, topic, recording.write, qos, raw=True)
        self.get_logger().info(f'a new publisher on {topic}: now {describe(qos)}')

    def _skip(self, topic: str, reason: str) -> None:
        self._skipped.add(topic)
        self.get_logger().warning(f'not recording {topic}: {reason}')

    def close(self) -> None:
        """Finish the bag (MCAP summary and metadata.yaml) and log what it holds."""
        self._writer.close()
        total = sum(self._counts.values())
        per_topic = ', '.join(f'{t} {n}' for t, n in sorted(self._counts.items()))
        self.get_logger().info(f'wrote {total} messages to {self._output}'
                               + (f': {per_topic}' if per_topic else ''))
        missing = sorted(self._wanted - set(self._counts))
        if missing:
            self.get_logger().warning(f'no messages on {", ".join(missing)}')


def main(args: list[str] | None = None) -> None:
    argv = sys.argv if args is None else args
    argparse.ArgumentParser(
        prog='record', description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    ).parse_args(remove_ros_args(argv)[1:])
    # Ctrl-C and SIGTERM only set a flag: the executor is never interrupted in the middle
    # of writing a message; the spin then ends and the bag is closed.
    run_node(BagRecorder, 'bag_recorder', (BagError,), argv,
             spin=spin_until_signal(lambda node: node.done), cleanup=BagRecorder.close)


if __name__ == '__main__':
    main()

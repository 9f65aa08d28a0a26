"""Play a rosbag2 bag (MCAP or sqlite3) back into the graph, as `ros2 bag play` would.

    ros2 run daq_driver play --ros-args -p bag:=run_bag [-p rate_factor:=1.0]
        [-p topics:="[/friction_wheel/samples]"] [-p publish_clock:=true]

Parameters:
  bag                   rosbag2 directory or .mcap file (required)
  rate_factor           playback speed: 1 = as recorded, 0 = as fast as the subscribers
                        take the messages, nothing lost (reliable keep-all QoS)
  topics                topics to play; empty (the default) = every topic of the bag
  publish_clock         also publish /clock with the recorded time (`--clock`); the
                        bag's own /clock is then not played
  reliable              reliable keep-all QoS at every rate (durability as recorded)
  wait_for_subscribers  start once this many subscribers are matched on the first
                        message's topic (at rate_factor 0 at least 1)
  exit_at_end           exit at the end of the bag; false = keep serving latched topics

Every message is published as the serialized bytes in the bag, in recorded order, paced
by the recorded (receive) timestamps divided by rate_factor. Each topic is published
with the QoS its recorded publishers offered: best effort if any was, transient-local if
all were.
"""

from __future__ import annotations

import argparse
from collections import Counter
from collections.abc import Sequence
import sys
import time

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rclpy.time import Time
from rclpy.utilities import remove_ros_args
from rosbags.interfaces import Connection, Qos
from rosgraph_msgs.msg import Clock

from daq_driver.bag_io import BagError, matching_qos, message_class, open_bag
from daq_driver.subscriber_gate import SubscriberGate
from snowplow_runtime.node_main import run_node, spin_until_signal

"""s to wait after the subscribers matched before playback starts (as daq_node does)."""

PLAY_DEPTH = 10
"""History depth of the paced publishers (rclpy's default)."""

MAX_PER_TICK = 400
"""Messages published per timer tick at most, so the executor stays responsive."""

ACK_TIMEOUT = Duration(seconds=10)
"""How long the end of the bag waits for subscribers to acknowledge reliable messages."""


def playback_qos(recorded: Sequence[Qos], lossless: bool) -> QoSProfile:
    """The publisher QoS of a topic: matched to the publishers it was recorded from, or
    reliable keep-all (durability kept) when nothing may be lost."""
    offered = [QoSProfile(depth=1, reliability=ReliabilityPolicy(q.reliability.value),
                          durability=DurabilityPolicy(q.durability.value)) for q in recorded]
    qos = matching_qos(offered, PLAY_DEPTH)
    if lossless:
        qos.history = HistoryPolicy.KEEP_ALL
        qos.reliability = ReliabilityPolicy.RELIABLE
    return qos


def select_topics(connections: Sequence[Connection], topics: Sequence[str]
                  ) -> dict[str, list[Connection]]:
    """The bag's connections per topic to play: `topics`, or every topic if empty."""
    by_topic: dict[str, list[Connection]] = {}
    for connection in connections:
        by_topic.setdefault(connection.topic, []).append(connection)
    missing = sorted(set(topics) - set(by_topic))
    if missing:
        raise BagError(f'the bag has no topic {", ".join(missing)}; '
                       f'its topics: {", ".join(sorted(by_topic))}')
    selected = {t: c for t, c in by_topic.items() if not topics or t in topics}
    for topic, group in selected.items():
        if len({c.msgtype for c in group}) > 1:
            raise BagError(f'topic {topic} has several types in the bag: '
                           f'{", ".join(sorted({c.msgtype for c in group}))}')
    return selected


class BagPlayer(Node):
    """Publishes a bag's messages, paced by their recorded time."""

    def __init__(self, **kwargs) -> None:
        super().__init__('bag_player', **kwargs)
        try:
            self._declare_parameters()
        except ParameterException as error:
            raise BagError(f'bad parameter: {error}') from None
        p = self.get_parameter
        path = p('bag').value
        if not path:
            raise BagError('no bag given: -p bag:=<rosbag2 directory or .mcap file>')
        self._rate = p('rate_factor').value
        lossless = self._rate == 0.0 or p('reliable').value
        self._min_subscribers = max(int(self._rate == 0.0), p('wait_for_subscribers').value)
        self._exit_at_end = p('exit_at_end').value
        topics = self.get_parameter_or('topics', Parameter('topics', value=[])).value or []
        self._clock_pub = self.create_publisher(Clock, '/clock', 10) \
            if p('publish_clock').value else None

        self._reader = open_bag(path)
        try:
            selected = select_topics(self._reader.connections, topics)
            if self._clock_pub is not None and selected.pop('/clock', None):
                self.get_logger().info("publish_clock: the bag's own /clock is not played")
            self._topic_publishers: dict[str, Publisher] = {}
            for topic, group in selected.items():
                try:
                    msg_class = message_class(group[0].msgtype)
                except BagError as error:
                    self.get_logger().warning(f'not playing {topic}: {error}')
                    continue
                qos = playback_qos([q for c in group for q in c.ext.offered_qos_profiles],
                                   lossless)
                self._topic_publishers[topic] = self.create_publisher(msg_class, topic, qos)
            if not self._topic_publishers:
                raise BagError(f'no topic of {path} can be played')
            self._messages = self._reader.messages(connections=[
                c for t in self._topic_publishers for c in selected[t]])
            self._next = next(self._messages, None)
            if self._next is None:
                raise BagError(f'no messages to play in {path}')
        except Exception:
            self._reader.close()
            raise
        self._bag_t0 = self._next[1]
        self._wall_t0: float | None = None
        self._gate: SubscriberGate | None = None
        self._clock_ns = -1
        self._counts: Counter[str] = Counter()
        self.finished = Future()  # done at the end of the bag when exit_at_end
        self._timer = self.create_timer(0.002 if self._rate == 0.0 else 0.005, self._pace)
        self.get_logger().info(
            f'playing {", ".join(sorted(self._topic_publishers))} from {path} at rate factor '
            f'{self._rate:g}' + (f', once {self._min_subscribers} subscriber(s) match'
                                 if self._min_subscribers else ''))

    def _declare_parameters(self) -> None:
        d = self.declare_parameter
        d('bag', '', ParameterDescriptor(
            description='rosbag2 directory or .mcap file', read_only=True))
        d('rate_factor', 1.0, ParameterDescriptor(
            description='playback speed: 1 = as recorded, 0 = as fast as subscribers take it',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1000.0)]))
        d('topics', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description='topics to play; empty = every topic of the bag', read_only=True))
        d('publish_clock', False, ParameterDescriptor(
            description='publish /clock with the recorded time', read_only=True))
        d('reliable', False, ParameterDescriptor(
            description='reliable keep-all QoS instead of the recorded QoS', read_only=True))
        d('wait_for_subscribers', 0, ParameterDescriptor(
            description='start once this many subscribers are matched on the first topic '
            '(at rate_factor 0 at least 1)', read_only=True,
            integer_range=[IntegerRange(from_value=0, to_value=100)]))
        d('exit_at_end', True, ParameterDescriptor(
            description='exit at the end of the bag', read_only=True))

    def _pace(self) -> None:
        """Publish every message that is due (recorded time / rate_factor), or at rate 0
        as fast as the reliable keep-all publishers let us."""
        if self._wall_t0 is None:
            if not self._listeners_ready():
                return
            self._wall_t0 = time.monotonic()
        for _ in range(MAX_PER_TICK):
            connection, stamp_ns, raw = self._next
            if self._rate != 0.0 and time.monotonic() < \
                    self._wall_t0 + (stamp_ns - self._bag_t0) * 1e-9 / self._rate:
                return
            if self._clock_pub is not None and stamp_ns > self._clock_ns:
                self._clock_pub.publish(Clock(clock=Time(nanoseconds=stamp_ns).to_msg()))
                self._clock_ns = stamp_ns
            self._topic_publishers[connection.topic].publish(raw)
            self._counts[connection.topic] += 1
            self._next = next(self._messages, None)
            if self._next is None:
                self._end()
                return

    def _listeners_ready(self) -> bool:
        """Enough subscribers matched on the first message's topic (SubscriberGate)."""
        if self._gate is None:
            publisher = self._topic_publishers[self._next[0].topic]
            self._gate = SubscriberGate(publisher.get_subscription_count,
                                        self._min_subscribers)
        return self._gate.is_open()

    def _end(self) -> None:
        """Let reliable subscribers catch up, then report and finish."""
        self._timer.cancel()
        for publisher in self._topic_publishers.values():
            publisher.wait_for_all_acked(ACK_TIMEOUT)
        elapsed = time.monotonic() - self._wall_t0
        per_topic = ', '.join(f'{t} {n}' for t, n in sorted(self._counts.items()))
        self.get_logger().info(f'end of bag: {sum(self._counts.values())} messages in '
                               f'{elapsed:.2f} s: {per_topic}')
        if self._exit_at_end:
            self.finished.set_result(True)

    def destroy_node(self) -> None:
        self._reader.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    argv = sys.argv if args is None else args
    argparse.ArgumentParser(
        prog='play', description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    ).parse_args(remove_ros_args(argv)[1:])
    run_node(BagPlayer, 'bag_player', (BagError,), argv,
             spin=spin_until_signal(lambda node: node.finished.done()))


if __name__ == '__main__':
    main()

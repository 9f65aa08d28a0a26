"""The README's topic tables are what the running graph offers.

Every node the truck runs is started from the install (daq_node on its simulator, the
RoadWatch driver on a simulated sensor over a pty, the relay on its sim backend, the
vehicle bus and GNSS nodes on their simulated truck and receiver). Every
topic they publish must be a row of a `### Topics` table (the README's, or that of
docs/topics.md for the truck's other inputs and records), with the row's type
and QoS; its `ros2 topic echo` example must name that topic and a field the message has
(there is no ros2cli here, so the example is parsed rather than run), and a rate the row
states is measured on the running graph.
"""

from __future__ import annotations

import importlib
from pathlib import Path
import re
import time
from typing import NamedTuple

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from roadwatch_driver.simulator import RoadWatchSimulator

from node_processes import interrupt, start, wait_until
from snowplow_graph import TRUCK_GRAPH
from topic_probe import TopicProbe
from workspace import README, WORKSPACE

QOS = {
    'sensor': (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
    'reliable': (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    'latched': (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
}
TOPIC_TABLES = (README, WORKSPACE / 'docs' / 'topics.md')
"""Where the topic tables are: the README's main one, the rest in docs/topics.md."""
NOT_PUBLISHED_BY_DEFAULT = {'/clock'}
"""Rows the default graph does not publish (daq_node publish_clock:=false)."""
ROS_INTERNAL = {'/rosout', '/parameter_events'}
RATE_WINDOW_S = 6.0
"""How long each stated rate is measured."""
RATE_TOLERANCE = 0.3
"""Relative tolerance of a measured rate (a loaded two-core machine, a 6 s window)."""


class Row(NamedTuple):
    msg_type: str
    rate: str
    qos: str
    example: str


def readme_topics() -> dict[str, Row]:
    """topic: its row of the `### Topics` tables of the README and docs/topics.md."""
    rows = []
    for document in TOPIC_TABLES:
        section = re.search(r'^### Topics\n(.*?)(?=^#|\Z)', document.read_text(),
                            flags=re.S | re.M)
        assert section is not None, f'{document.name} has no "### Topics" section'
        found = re.findall(r'^\| `(/[^`]+)` \| `([^`]+)` \| ([^|]+) \| (\w+) \| `([^`]+)` \|$',
                           section.group(1), flags=re.M)
        assert found, f'the Topics table of {document.name} has no rows'
        rows += found
    return {topic: Row(msg_type, rate.strip(), qos, example)
            for topic, msg_type, rate, qos, example in rows}


def stated_rate_hz(rate: str) -> float | None:
    """The rate a row promises, in messages per second: its `N msg/s`, else its last
    `N Hz` (the total); None for an event-driven row ("each change")."""
    per_second = re.search(r'(\d+(?:\.\d+)?) msg/s', rate)
    if per_second:
        return float(per_second.group(1))
    hertz = re.findall(r'(\d+(?:\.\d+)?) Hz', rate)
    return float(hertz[-1]) if hertz else None


def echo_field(example: str) -> str | None:
    """The `--field` of a `ros2 topic echo` example, or None."""
    words = example.split()
    assert words[:3] == ['ros2', 'topic', 'echo'], example
    options = words[4:]
    known = {'--once': 0, '--field': 1}
    field = None
    while options:
        option = options.pop(0)
        assert option in known, f'{example}: unknown option {option}'
        if option == '--field':
            assert options, f'{example}: --field without a name'
            field = options.pop(0)
    return field


def message_class(msg_type: str) -> type:
    package, kind, name = msg_type.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def has_field(msg_class: type, path: str) -> bool:
    """Whether `path` (dotted, as ros2 topic echo --field takes it) names a field."""
    message = msg_class()
    for name in path.split('.'):
        if name not in message.get_fields_and_field_types():
            return False
        message = getattr(message, name)
    return True


def test_every_row_is_well_formed():
    for topic, row in readme_topics().items():
        assert re.fullmatch(r'\w+/msg/\w+', row.msg_type), (topic, row.msg_type)
        assert row.qos in QOS, (topic, row.qos)
        assert row.example.split()[:4] == ['ros2', 'topic', 'echo', topic], row.example


def test_every_example_field_is_a_field_of_the_topic_type():
    fields = 0
    for topic, row in readme_topics().items():
        field = echo_field(row.example)
        if field is not None:
            fields += 1
            assert has_field(message_class(row.msg_type), field), (topic, field)
    assert fields, 'no example names a --field'


def test_the_field_check_rejects_what_ros2_topic_echo_would():
    from friction_msgs.msg import WheelSamples
    assert has_field(WheelSamples, 'lateral_force')
    assert has_field(WheelSamples, 'header.stamp')
    assert not has_field(WheelSamples, 'lateral_force_n')
    assert echo_field('ros2 topic echo /x --field a.b --once') == 'a.b'
    assert stated_rate_hz('40 msg/s (10 samples each, 400 Hz)') == 40.0
    assert stated_rate_hz('each frame (simulator: 2 Hz)') == 2.0
    assert stated_rate_hz('1 Hz per node, relay_node 10 Hz (16 Hz together)') == 16.0
    assert stated_rate_hz('each change of the decision') is None


class Observed(NamedTuple):
    publishers: dict[str, list]
    """topic: publisher endpoint infos of the graph's nodes."""
    rates: dict[str, float]
    """topic: measured messages per second, for every row that states a rate."""


@pytest.fixture(scope='module')
def graph(tmp_path_factory: pytest.TempPathFactory) -> Observed:
    """The whole graph running on its defaults: what it offers and how often."""
    link = str(Path(tmp_path_factory.mktemp('roadwatch')) / 'roadwatch')
    table = readme_topics()
    timed = {topic: row for topic, row in table.items()
             if topic not in NOT_PUBLISHED_BY_DEFAULT and stated_rate_hz(row.rate) is not None}
    procs = []
    with RoadWatchSimulator(pavement_temperature_c=-12.0, link_path=link), \
            TopicProbe('topic_table_probe') as probe:
        for topic, row in timed.items():
            reliability, _ = QOS[row.qos]
            probe.record(topic, message_class(row.msg_type),
                         QoSProfile(depth=200, reliability=reliability))
        try:
            record = Path(tmp_path_factory.mktemp('record')) / 'shift.gpkg'
            settings = {'roadwatch_node': f'port:={link}',
                        'treatment_logger_node': f'record_file:={record}'}
            for package, name in TRUCK_GRAPH:
                args = ['--ros-args', '-p', settings[name]] if name in settings else []
                procs.append(start(package, name, *args))
            names = {name for _, name in TRUCK_GRAPH}
            assert wait_until(lambda: names <= set(probe.node.get_node_names()), 60)
            expected = set(table) - NOT_PUBLISHED_BY_DEFAULT
            wait_until(lambda: all(probe.node.get_publishers_info_by_topic(topic)
                                   for topic in expected), 30)
            # every timed topic has delivered: the window starts (the DAQ streams its 37 s
            # scenario, so the window lies within it)
            assert probe.wait_for(lambda: all(probe.messages(topic) for topic in timed), 30), \
                [topic for topic in timed if not probe.messages(topic)]
            start_s = time.monotonic()
            wait_until(lambda: time.monotonic() - start_s >= RATE_WINDOW_S, RATE_WINDOW_S + 5)
            end_s = time.monotonic()
            rates = {topic: sum(start_s <= t < end_s for t, _ in probe.timed_messages(topic))
                     / (end_s - start_s) for topic in timed}
            topics = {topic: probe.node.get_publishers_info_by_topic(topic)
                      for topic, _ in probe.node.get_topic_names_and_types()
                      if topic not in ROS_INTERNAL}
        finally:
            exits = [interrupt(proc) for proc in procs]
    assert all(code == 0 for code, _ in exits), exits
    publishers = {topic: [i for i in infos if i.node_name in names]
                  for topic, infos in topics.items()
                  if any(i.node_name in names for i in infos)}
    return Observed(publishers, rates)


def test_the_graph_publishes_what_the_table_says(graph: Observed):
    table = readme_topics()
    offered = graph.publishers
    assert set(offered) <= set(table), f'not in the README: {set(offered) - set(table)}'
    assert set(table) - set(offered) == NOT_PUBLISHED_BY_DEFAULT
    for topic, infos in offered.items():
        row = table[topic]
        for info in infos:
            assert info.topic_type == row.msg_type, (topic, info.node_name, info.topic_type)
            qos = (info.qos_profile.reliability, info.qos_profile.durability)
            assert qos == QOS[row.qos], (topic, info.node_name, qos)


def test_the_stated_rates_are_measured(graph: Observed):
    table = readme_topics()
    assert graph.rates, 'no row states a rate'
    wrong = {topic: (round(measured, 1), stated_rate_hz(table[topic].rate))
             for topic, measured in graph.rates.items()
             if abs(measured - stated_rate_hz(table[topic].rate))
             > RATE_TOLERANCE * stated_rate_hz(table[topic].rate)}
    assert not wrong, f'measured / stated msg/s: {wrong}'

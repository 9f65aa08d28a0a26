"""The README's topic table is what the running graph offers.

Every node the truck runs is started from the install (daq_node on its simulator, the
RoadWatch driver on a simulated sensor over a pty, the relay on its sim backend, the
vehicle bus and GNSS nodes on their simulated truck and receiver). Every
topic they publish must be a row of the README's `### Topics` table, with the row's type
and QoS, and its `ros2 topic echo` example must name that topic.
"""

from __future__ import annotations

from pathlib import Path
import re

import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from roadwatch_driver.simulator import RoadWatchSimulator

from node_processes import interrupt, start, wait_until
from snowplow_graph import TRUCK_GRAPH
from topic_probe import TopicProbe
from workspace import README

QOS = {
    'sensor': (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
    'reliable': (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    'latched': (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
}
NOT_PUBLISHED_BY_DEFAULT = {'/clock'}
"""Rows the default graph does not publish (daq_node publish_clock:=false)."""
ROS_INTERNAL = {'/rosout', '/parameter_events'}


def readme_topics() -> dict[str, tuple[str, str, str]]:
    """topic: (type, QoS name, example) from the README's `### Topics` table."""
    section = re.search(r'^### Topics\n(.*?)(?=^#)', README.read_text(), flags=re.S | re.M)
    assert section is not None, 'README has no "### Topics" section'
    rows = re.findall(r'^\| `(/[^`]+)` \| `([^`]+)` \| [^|]+ \| (\w+) \| `([^`]+)` \|$',
                      section.group(1), flags=re.M)
    assert rows, 'the Topics table has no rows'
    return {topic: (msg_type, qos, example) for topic, msg_type, qos, example in rows}


def test_every_row_is_well_formed():
    for topic, (msg_type, qos, example) in readme_topics().items():
        assert re.fullmatch(r'\w+/msg/\w+', msg_type), (topic, msg_type)
        assert qos in QOS, (topic, qos)
        assert example.split()[:4] == ['ros2', 'topic', 'echo', topic], example


@pytest.fixture(scope='module')
def graph_topics(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list]:
    """topic: publisher endpoint infos, of the whole graph running on its defaults."""
    link = str(Path(tmp_path_factory.mktemp('roadwatch')) / 'roadwatch')
    procs = []
    with RoadWatchSimulator(pavement_temperature_c=-12.0, link_path=link), \
            TopicProbe('topic_table_probe') as probe:
        try:
            for package, name in TRUCK_GRAPH:
                args = ['--ros-args', '-p', f'port:={link}'] if name == 'roadwatch_node' else []
                procs.append(start(package, name, *args))
            names = {name for _, name in TRUCK_GRAPH}
            assert wait_until(lambda: names <= set(probe.node.get_node_names()), 60)
            expected = set(readme_topics()) - NOT_PUBLISHED_BY_DEFAULT
            wait_until(lambda: all(probe.node.get_publishers_info_by_topic(topic)
                                   for topic in expected), 30)
            topics = {topic: probe.node.get_publishers_info_by_topic(topic)
                      for topic, _ in probe.node.get_topic_names_and_types()
                      if topic not in ROS_INTERNAL}
        finally:
            exits = [interrupt(proc) for proc in procs]
    assert all(code == 0 for code, _ in exits), exits
    return {topic: [i for i in infos if i.node_name in names] for topic, infos in topics.items()
            if any(i.node_name in names for i in infos)}


def test_the_graph_publishes_what_the_table_says(graph_topics: dict[str, list]):
    table = readme_topics()
    assert set(graph_topics) <= set(table), f'not in the README: {set(graph_topics) - set(table)}'
    assert set(table) - set(graph_topics) == NOT_PUBLISHED_BY_DEFAULT
    for topic, infos in graph_topics.items():
        msg_type, qos, _ = table[topic]
        for info in infos:
            assert info.topic_type == msg_type, (topic, info.node_name, info.topic_type)
            offered = (info.qos_profile.reliability, info.qos_profile.durability)
            assert offered == QOS[qos], (topic, info.node_name, offered)

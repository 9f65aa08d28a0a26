"""The `record` and `play` tools over DDS.

A bag recorded from the running graph is complete after Ctrl-C and carries everything
`ros2 bag` needs, message definitions included; playback delivers every message of a
bag in order and byte for byte, at the recorded pace divided by rate_factor.
"""

from __future__ import annotations

from itertools import pairwise
from pathlib import Path
import subprocess
import time

import numpy as np
import pytest
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import MessageDefinitionFormat
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
import yaml

from daq_driver.bag_io import friction_typestore
from daq_driver.scenario_export import main as simulate
from friction_msgs.msg import ApplicatorState, FrictionEstimate, WheelSamples

from msg_samples import as_plain
from node_processes import finish, interrupt, start
from topic_probe import TopicProbe

RELIABLE_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SAMPLES = '/friction_wheel/samples'
TRUTH = '/ground_truth/friction'


def ros_args(*params: str) -> list[str]:
    return ['--ros-args', *(arg for param in params for arg in ('-p', param))]


def bag_messages(bag: Path, topic: str) -> list[tuple[int, bytes]]:
    """(timestamp ns, serialized message) of every message on `topic`, in bag order."""
    with AnyReader([bag], default_typestore=friction_typestore()) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [(stamp, bytes(raw)) for _, stamp, raw in reader.messages(connections)]


def play(bag: Path, *params: str) -> tuple[int, str]:
    """Run `play` on `bag` to its end; its exit code and output."""
    proc = start('daq_driver', 'play', *ros_args(f'bag:={bag}', *params))
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        return interrupt(proc)
    return finish(proc)


def recording(probe: TopicProbe, topic: str) -> bool:
    """The recorder has subscribed to `topic`."""
    return any(info.node_name == 'bag_recorder'
               for info in probe.node.get_subscriptions_info_by_topic(topic))


@pytest.fixture(scope='module')
def simulated_bag(tmp_path_factory) -> Path:
    """10 s of a simulated skid-pad run, written to MCAP as the `simulate` tool does."""
    path = tmp_path_factory.mktemp('bags') / 'skid_pad_20mph'
    assert simulate(['--scenario', 'skid_pad_20mph', '--duration', '10',
                     '--output-bag', str(path)]) == 0
    return path


def test_record_captures_the_graph_and_ctrl_c_leaves_a_complete_bag(tmp_path):
    bag = tmp_path / 'graph'
    with TopicProbe('record_probe') as probe:
        # Latched state published before the recorder exists must still be recorded.
        probe.publisher('/applicator/state', ApplicatorState, LATCHED).publish(
            ApplicatorState(applicator_on=True, commanded_on=True, backend='sim'))
        probe.record(SAMPLES, WheelSamples, qos_profile_sensor_data)
        started_ns = time.time_ns()
        recorder = start('daq_driver', 'record', *ros_args(f'output:={bag}'))
        daq = None
        try:
            assert probe.wait_for(lambda: recording(probe, '/applicator/state'), 30)
            daq = start('daq_driver', 'daq_node')
            assert probe.wait_for(lambda: recording(probe, SAMPLES), 30)
            # A best-effort publisher joins the latched topic: the recorder must relax.
            best_effort = probe.publisher('/applicator/state', ApplicatorState,
                                          qos_profile_sensor_data)
            count = len(probe.messages(SAMPLES))
            deadline = time.monotonic() + 30
            while len(probe.messages(SAMPLES)) < count + 80 and time.monotonic() < deadline:
                best_effort.publish(ApplicatorState(backend='gpiod'))
                time.sleep(0.05)
            assert len(probe.messages(SAMPLES)) >= count + 80
        finally:
            code, out = interrupt(recorder)
            if daq is not None:
                interrupt(daq)
        stopped_ns = time.time_ns()
        live = {m.first_sequence: m for m in probe.messages(SAMPLES)}
    assert code == 0, out
    assert 'Traceback' not in out and f'messages to {bag}' in out, out

    # Only the standard types: the friction_msgs definitions must come from the bag.
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = {c.topic: c for c in reader.connections}
        recorded: dict[str, list] = {topic: [] for topic in connections}
        for connection, stamp, raw in reader.messages():
            assert started_ns < stamp < stopped_ns  # receive time on the node's clock
            recorded[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    samples = connections[SAMPLES]
    assert samples.msgtype == 'friction_msgs/msg/WheelSamples'
    assert samples.msgdef.format == MessageDefinitionFormat.MSG
    assert 'uint64 first_sequence' in samples.msgdef.data

    batches = recorded[SAMPLES]
    assert len(batches) >= 60
    assert all(b.first_sequence == a.first_sequence + len(a.lateral_force)
               for a, b in pairwise(batches)), 'gap or duplicate'
    common = [b for b in batches if b.first_sequence in live]
    assert len(common) >= 60
    for batch in common:  # what was recorded is what the graph carried
        assert np.array_equal(batch.lateral_force, live[batch.first_sequence].lateral_force)
    assert any(s.name.startswith('daq_node') for array in recorded['/diagnostics']
               for s in array.status)
    latched, *later = recorded['/applicator/state']
    assert latched.applicator_on and latched.commanded_on and latched.backend == 'sim'
    assert later and all(state.backend == 'gpiod' for state in later)
    assert 'a new publisher on /applicator/state: now best_effort, volatile' in out, out

    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert all((bag / name).is_file() and name.endswith('.mcap')
               for name in info['relative_file_paths'])
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert topics[SAMPLES]['message_count'] == len(batches)
    for entry in topics.values():
        meta = entry['topic_metadata']
        assert meta['serialization_format'] == 'cdr'
        assert meta['type_description_hash'].startswith('RIHS01_')
        assert meta['offered_qos_profiles'], meta['name']
    assert topics[SAMPLES]['topic_metadata']['offered_qos_profiles'][0]['reliability'] \
        == 'best_effort'
    assert topics['/applicator/state']['topic_metadata']['offered_qos_profiles'][0][
        'durability'] == 'transient_local'


def test_play_at_rate_0_delivers_every_message_in_order_unchanged(simulated_bag):
    expected = {topic: bag_messages(simulated_bag, topic) for topic in (SAMPLES, TRUTH)}
    raw_samples: list[bytes] = []
    with TopicProbe('play_probe') as probe:
        probe.record(SAMPLES, WheelSamples, RELIABLE_ALL)
        probe.record(TRUTH, FrictionEstimate, RELIABLE_ALL)
        probe.node.create_subscription(WheelSamples, SAMPLES, raw_samples.append, RELIABLE_ALL,
                                       raw=True)
        code, out = play(simulated_bag, 'rate_factor:=0.0', 'wait_for_subscribers:=2')
        assert code == 0, out
        received = {topic: probe.messages(topic) for topic in (SAMPLES, TRUTH)}
    assert raw_samples == [raw for _, raw in expected[SAMPLES]]
    for topic, msg_type in ((SAMPLES, WheelSamples), (TRUTH, FrictionEstimate)):
        assert len(received[topic]) == len(expected[topic]) == 400, topic
        for msg, (_, raw) in zip(received[topic], expected[topic], strict=True):
            assert as_plain(msg) == as_plain(deserialize_message(raw, msg_type))


def test_play_at_rate_5_publishes_the_recorded_clock_five_times_faster(simulated_bag):
    stamps = sorted({stamp for stamp, _ in bag_messages(simulated_bag, SAMPLES)})
    with TopicProbe('clock_probe') as probe:
        probe.record('/clock', Clock, RELIABLE_ALL)
        probe.record(SAMPLES, WheelSamples, RELIABLE_ALL)
        code, out = play(simulated_bag, 'rate_factor:=5.0', 'publish_clock:=true',
                         'wait_for_subscribers:=1')
        assert code == 0, out
        clock = [m.clock.sec * 10**9 + m.clock.nanosec for m in probe.messages('/clock')]
        arrivals = [t for t, _ in probe.timed_messages(SAMPLES)]
    assert clock == stamps  # every recorded stamp, in order, once
    assert len(arrivals) == len(stamps)
    expected_s = (stamps[-1] - stamps[0]) * 1e-9 / 5.0
    assert 0.75 * expected_s < arrivals[-1] - arrivals[0] < 1.5 * expected_s + 0.5


def test_play_reads_sqlite3_and_plays_only_the_selected_topics(simulated_bag, tmp_path):
    bag = tmp_path / 'sqlite_bag'
    store = friction_typestore()
    with Writer(bag, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        for topic, msgtype in ((SAMPLES, 'friction_msgs/msg/WheelSamples'),
                               (TRUTH, 'friction_msgs/msg/FrictionEstimate')):
            connection = writer.add_connection(topic, msgtype, typestore=store)
            for stamp, raw in bag_messages(simulated_bag, topic)[:40]:
                writer.write(connection, stamp, raw)
    with TopicProbe('sqlite_probe') as probe:
        probe.record(SAMPLES, WheelSamples, RELIABLE_ALL)
        probe.record(TRUTH, FrictionEstimate, RELIABLE_ALL)
        code, out = play(bag, 'rate_factor:=0.0', f'topics:=[{SAMPLES}]')
        assert code == 0, out
        assert [m.first_sequence for m in probe.messages(SAMPLES)] == list(range(0, 400, 10))
        assert probe.messages(TRUTH) == []


def test_bad_settings_fail_clearly(simulated_bag):
    cases = [  # (tool, parameters, what the one fatal line must say)
        ('play', ('bag:=/nonexistent_bag',), 'bag /nonexistent_bag does not exist'),
        ('play', ('rate_factor:=-1.0',), 'rate_factor out of range'),
        ('play', (f'bag:={simulated_bag}', 'topics:=[/nowhere]'), 'the bag has no topic'),
        ('record', (f'output:={simulated_bag}',), 'exists already'),
    ]
    procs = [start('daq_driver', tool, *ros_args(*params)) for tool, params, _ in cases]
    for proc, (tool, params, message) in zip(procs, cases, strict=True):
        code, out = finish(proc, timeout=30)
        assert code == 1, (tool, params, out)
        assert message in out and 'Traceback' not in out, (tool, params, out)

"""rosbag2 (MCAP or sqlite3) input and output of friction-wheel samples, with rosbags.

Bags hold `friction_msgs/msg/WheelSamples` exactly as the DAQ node publishes them, so
`ros2 bag play` on the truck and the node's `bag` source read the same files. The
custom types are registered from the installed package's own .msg files. The helpers
shared by the `record` and `play` tools (opening a bag, the generated class of a message
type, and the QoS that matches a set of publishers) live here too.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, fields, replace
import importlib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from daq_driver.errors import DaqError

if TYPE_CHECKING:  # the simulator (scipy) is not loaded by readers of bags
    from daq_driver.wheel_simulator import SimBatch

WHEEL_SAMPLES = 'friction_msgs/msg/WheelSamples'
FRICTION_ESTIMATE = 'friction_msgs/msg/FrictionEstimate'


class BagError(DaqError):
    """A bag cannot be read or has no usable wheel-sample topic."""


def friction_typestore() -> Typestore:
    """The Jazzy typestore plus friction_msgs, from the installed .msg files."""
    from ament_index_python.packages import get_package_share_directory

    store = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = Path(get_package_share_directory('friction_msgs')) / 'msg'
    types = {}
    for path in sorted(msg_dir.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'friction_msgs/msg/{path.stem}'))
    store.register(types)
    return store


def open_bag(path: str | Path) -> AnyReader:
    """An open reader of a rosbag2 (MCAP or sqlite3) directory or .mcap file."""
    if not Path(path).exists():
        raise BagError(f'bag {path} does not exist')
    try:
        reader = AnyReader([Path(path)], default_typestore=friction_typestore())
        reader.open()
    except Exception as error:  # rosbags raises several types for unreadable bags
        raise BagError(f'cannot read bag {path}: {error}') from error
    return reader


def message_class(msgtype: str) -> type:
    """The generated Python class of `package/msg/Name` (or `package/srv/Name_Event`)."""
    try:
        package, kind, name = msgtype.split('/')
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ValueError, ImportError, AttributeError):
        raise BagError(f'message type {msgtype} is not installed') from None


def matching_qos(offered: Sequence[QoSProfile], depth: int) -> QoSProfile:
    """A profile compatible with every offered one: reliable and transient-local only if
    all of them are (a reliable reader does not match a best-effort writer), as rosbag2
    adapts its subscriptions. No profile at all gives reliable, volatile."""
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                    for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class RecordedBatch:
    """One WheelSamples message from a bag, as arrays; `stamp_s` is its first sample."""

    stamp_s: float
    first_sequence: int
    sample_rate: float
    lateral_force_n: np.ndarray
    lateral_accel_mps2: np.ndarray
    vertical_accel_mps2: np.ndarray
    speed_mps: np.ndarray
    flags: np.ndarray
    dropped_samples: int


def read_wheel_samples(path: str | Path, topic: str = '') -> Iterator[RecordedBatch]:
    """Every WheelSamples message of `topic` (or the only such topic) in bag order."""
    reader = open_bag(path)
    try:
        connections = [c for c in reader.connections if c.msgtype == WHEEL_SAMPLES
                       and (not topic or c.topic == topic)]
        if len(connections) != 1:
            found = sorted({c.topic for c in reader.connections if c.msgtype == WHEEL_SAMPLES})
            wanted = f'topic {topic!r}' if topic else 'a single WheelSamples topic'
            raise BagError(f'bag {path} has no {wanted}; WheelSamples topics: {found}')
        for connection, _, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, connection.msgtype)
            yield RecordedBatch(
                msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, int(msg.first_sequence),
                float(msg.sample_rate), msg.lateral_force, msg.lateral_acceleration,
                msg.vertical_acceleration, msg.speed, msg.flags, int(msg.dropped_samples))
    finally:
        reader.close()


class McapBatchWriter:
    """Writes simulated batches to an MCAP bag: the samples and the ground-truth μ.

    `/friction_wheel/samples` carries WheelSamples as the DAQ node would publish them;
    `/ground_truth/friction` carries the simulator's μ per sample as a FrictionEstimate.
    """

    def __init__(self, path: str | Path, sample_rate_hz: float = 400.0, batch_size: int = 10,
                 topic: str = '/friction_wheel/samples',
                 truth_topic: str = '/ground_truth/friction') -> None:
        self._store = friction_typestore()
        self._writer = Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._samples = self._writer.add_connection(topic, WHEEL_SAMPLES, typestore=self._store)
        self._truth = self._writer.add_connection(truth_topic, FRICTION_ESTIMATE,
                                                  typestore=self._store)
        self._rate = sample_rate_hz
        self._batch_size = batch_size
        self._sequence = 0

    def write(self, batch: SimBatch) -> None:
        """Write a SimBatch as messages of `batch_size` samples, as the DAQ node would."""
        for start in range(0, len(batch), self._batch_size):
            part = slice(start, start + self._batch_size)
            self._write_message(replace(batch, **{f.name: getattr(batch, f.name)[part]
                                                  for f in fields(batch)}))

    def _write_message(self, batch: SimBatch) -> None:
        n = len(batch)
        types = self._store.types
        stamp_ns = round(float(batch.time_s[0]) * 1e9)
        header = types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9,
                                                     nanosec=stamp_ns % 10**9),
            frame_id='friction_wheel')
        samples = types[WHEEL_SAMPLES](
            header=header, first_sequence=self._sequence, sample_rate=self._rate,
            lateral_force=np.asarray(batch.lateral_force_n, float),
            lateral_acceleration=np.asarray(batch.lateral_accel_mps2, float),
            vertical_acceleration=np.asarray(batch.vertical_accel_mps2, float),
            speed=np.asarray(batch.speed_mps, float), flags=np.zeros(n, np.uint8),
            dropped_samples=0)
        truth = types[FRICTION_ESTIMATE](
            header=header, first_sequence=self._sequence, sample_rate=self._rate,
            mu=np.asarray(batch.mu_true, float), mu_stddev=np.zeros(n),
            filtered_force=np.asarray(batch.lateral_force_n, float),
            valid=np.ones(n, bool), speed=np.asarray(batch.speed_mps, float),
            normal_force=float(np.mean(batch.normal_force_n)), filter_type=0)
        for connection, msg in ((self._samples, samples), (self._truth, truth)):
            self._writer.write(connection, stamp_ns,
                               self._store.serialize_cdr(msg, connection.msgtype))
        self._sequence += n

    def close(self) -> None:
        self._writer.close()

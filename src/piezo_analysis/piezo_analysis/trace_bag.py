"""Piezo traces in rosbag2 bags (MCAP or sqlite3), as friction_msgs/msg/PiezoVoltage.

Sample i of a message was taken at header stamp + i / sample_rate (voltage_stream). Bags
are read and written with rosbags; the friction_msgs types come from the installed
package's .msg files (ament index) and, for reading, from the definitions a bag embeds,
which rosbags prefers when present. Topic names are absolute, as `ros2 bag record`
stores them: 'piezo/voltage' and '/piezo/voltage' are the same topic.
"""

from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
import numpy as np
from numpy.typing import ArrayLike, NDArray
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from piezo_analysis.errors import PiezoAnalysisError, TraceFormatError
from piezo_analysis.trace_csv import read_trace_csv
from piezo_analysis.voltage_stream import VoltageBatch, split_into_batches

PIEZO_VOLTAGE = "friction_msgs/msg/PiezoVoltage"
DEFAULT_TOPIC = "piezo/voltage"
BAG_FILE_SUFFIXES = (".mcap", ".db3")

Trace = tuple[NDArray[np.float64], NDArray[np.float64]]


def friction_typestore() -> Typestore:
    """Jazzy types plus friction_msgs from the installed package (if it is installed)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        msg_dir = Path(get_package_share_directory("friction_msgs")) / "msg"
    except PackageNotFoundError:
        return store
    types = {}
    for path in sorted(msg_dir.glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"friction_msgs/msg/{path.stem}"))
    store.register(types)
    return store


def _absolute(topic: str) -> str:
    return "/" + topic.lstrip("/")


def is_trace_bag(path: str | Path) -> bool:
    """True for a rosbag2 directory or a bare .mcap / .db3 storage file."""
    path = Path(path)
    return path.is_dir() or path.suffix in BAG_FILE_SUFFIXES


def read_voltage_batches(path: str | Path, topic: str | None = None) -> list[VoltageBatch]:
    """PiezoVoltage messages of a bag, ordered by header stamp.

    topic None: the bag's only PiezoVoltage topic. Raises TraceFormatError when the topic
    is missing or ambiguous, has another type, or the bag cannot be read, and
    FileNotFoundError when the path does not exist.
    """
    path = Path(path)
    try:
        with AnyReader([path], default_typestore=friction_typestore()) as reader:
            topics = {name: info.msgtype for name, info in reader.topics.items()}
            candidates = sorted(name for name, kind in topics.items() if kind == PIEZO_VOLTAGE)
            if topic is None:
                if len(candidates) != 1:
                    raise TraceFormatError(
                        f"{path}: {len(candidates)} {PIEZO_VOLTAGE} topics "
                        f"({', '.join(candidates) or 'none'}); name one")
                wanted = candidates[0]
            else:
                wanted = _absolute(topic)
            if wanted not in topics:
                raise TraceFormatError(
                    f"{path}: no topic {wanted}; {PIEZO_VOLTAGE} topics: "
                    f"{', '.join(candidates) or 'none'}")
            if topics[wanted] != PIEZO_VOLTAGE:
                raise TraceFormatError(
                    f"{path}: topic {wanted} has type {topics[wanted]}, "
                    f"expected {PIEZO_VOLTAGE}")
            if PIEZO_VOLTAGE not in reader.typestore.fielddefs:
                raise TraceFormatError(
                    f"{path}: the bag does not define {PIEZO_VOLTAGE} and friction_msgs is "
                    f"not installed (source the workspace)")
            connections = [c for c in reader.connections if c.topic == wanted]
            batches = []
            for connection, log_time_ns, raw in reader.messages(connections=connections):
                msg = reader.deserialize(raw, connection.msgtype)
                stamp = msg.header.stamp
                try:
                    batches.append(VoltageBatch(
                        stamp_ns=stamp.sec * 1_000_000_000 + stamp.nanosec,
                        first_sequence=msg.first_sequence, sample_rate_hz=msg.sample_rate,
                        voltage_v=np.asarray(msg.voltage, dtype=float)))
                except TraceFormatError as error:
                    raise TraceFormatError(
                        f"{path}: message logged at {log_time_ns} ns: {error}") from None
    except (AnyReaderError, ReaderError) as error:
        raise TraceFormatError(f"{path}: cannot read the bag: {error}") from error
    return sorted(batches, key=lambda b: b.stamp_ns)


def read_trace_bag(path: str | Path, topic: str | None = None) -> Trace:
    """(time_s, voltage_v) of the PiezoVoltage topic of a bag (read_voltage_batches).

    Times are the absolute header times in seconds; a missing batch leaves a jump in
    time, which the analysis sees as such.
    """
    batches = read_voltage_batches(path, topic)
    if not batches:
        return np.empty(0), np.empty(0)
    return (np.concatenate([b.time_s for b in batches]),
            np.concatenate([b.voltage_v for b in batches]))


def read_trace(path: str | Path, topic: str | None = None) -> Trace:
    """A trace from a bag (is_trace_bag, read_trace_bag) or else a CSV (read_trace_csv)."""
    return read_trace_bag(path, topic) if is_trace_bag(path) else read_trace_csv(path)


def write_trace_bag(path: str | Path, time_s: ArrayLike, voltage_v: ArrayLike,
                    sample_rate_hz: float | None = None, batch: int = 100,
                    topic: str = DEFAULT_TOPIC) -> None:
    """Write a uniformly sampled trace as PiezoVoltage batches to a new MCAP bag directory.

    Batches as split_into_batches (stamp = first sample time, sequence from 0); each
    message is logged at its stamp. Voltages are stored exactly, times to the nanosecond.
    """
    store = friction_typestore()
    if PIEZO_VOLTAGE not in store.fielddefs:
        raise PiezoAnalysisError("friction_msgs is not installed (source the workspace)")
    piezo_voltage = store.types[PIEZO_VOLTAGE]
    header = store.types["std_msgs/msg/Header"]
    stamp = store.types["builtin_interfaces/msg/Time"]
    batches = split_into_batches(time_s, voltage_v, sample_rate_hz, batch)
    with Writer(Path(path), version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection(_absolute(topic), PIEZO_VOLTAGE, typestore=store)
        for b in batches:
            sec, nanosec = divmod(b.stamp_ns, 1_000_000_000)
            msg = piezo_voltage(header=header(stamp=stamp(sec=sec, nanosec=nanosec),
                                              frame_id=""),
                                first_sequence=b.first_sequence, sample_rate=b.sample_rate_hz,
                                voltage=b.voltage_v)
            writer.write(connection, b.stamp_ns, store.serialize_cdr(msg, PIEZO_VOLTAGE))

"""PiezoVoltage bags (MCAP) as traces: round trip, errors, and the command line on bags."""

import ament_index_python.packages
import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from piezo_analysis import trace_bag
from piezo_analysis.analyze_cli import main
from piezo_analysis.errors import TraceFormatError
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import beam_deflection
from piezo_analysis.trace_bag import (
    PIEZO_VOLTAGE,
    read_trace,
    read_trace_bag,
    read_voltage_batches,
    write_trace_bag,
)
from piezo_analysis.trace_csv import read_trace_csv, write_trace_csv
from piezo_analysis.voltage_stream import split_into_batches


def trace(slip_deg: float, seed: int):
    lateral = None
    if slip_deg:
        def lateral(x):
            return beam_deflection(x, 0.09, np.radians(slip_deg), 0.07)
    return synthetic_trace(PatchSpec(0.09, 174.75, lateral), TraceTiming(revolutions=2),
                           noise_v=0.001, bias_v=0.01, rng=np.random.default_rng(seed))


def test_round_trip_voltages_exact_times_to_the_nanosecond(tmp_path):
    run = trace(4.0, 1)
    voltage = run.voltage_v.copy()
    voltage[1234] = np.nan  # a missing sample stays missing
    write_trace_bag(tmp_path / "bag", run.time_s + 1000.0, voltage, batch=64)
    batches = read_voltage_batches(tmp_path / "bag")
    assert [b.first_sequence for b in batches] == list(range(0, run.time_s.size, 64))
    assert all(b.sample_rate_hz == pytest.approx(1000.0, rel=1e-6) for b in batches)
    time_s, voltage_v = read_trace_bag(tmp_path / "bag", "/piezo/voltage")
    np.testing.assert_array_equal(voltage_v, voltage)
    np.testing.assert_allclose(time_s, run.time_s + 1000.0, rtol=0.0, atol=1e-9)
    # The bare MCAP file reads the same; relative and absolute topic names are one topic.
    mcap = next((tmp_path / "bag").glob("*.mcap"))
    np.testing.assert_array_equal(read_trace(mcap, "piezo/voltage")[0], time_s)


def test_batches_carry_first_sample_time_and_sequence():
    batches = split_into_batches(np.arange(250) / 1000.0 + 2.0, np.arange(250.0), 1000.0, 100)
    assert [(b.stamp_ns, b.first_sequence, b.voltage_v.size) for b in batches] == [
        (2_000_000_000, 0, 100), (2_100_000_000, 100, 100), (2_200_000_000, 200, 50)]
    assert batches[2].time_s == pytest.approx(2.2 + np.arange(50) / 1000.0, abs=1e-12)
    with pytest.raises(TraceFormatError, match="uniformly"):
        split_into_batches([0.0, 0.001, 0.003], [0.0, 0.0, 0.0])


def test_definitions_embedded_in_the_bag_suffice(tmp_path, monkeypatch):
    run = trace(0.0, 2)
    write_trace_bag(tmp_path / "bag", run.time_s, run.voltage_v)

    def not_installed(name):
        raise ament_index_python.packages.PackageNotFoundError(name)

    monkeypatch.setattr(trace_bag, "get_package_share_directory", not_installed)
    assert PIEZO_VOLTAGE not in trace_bag.friction_typestore().fielddefs
    np.testing.assert_array_equal(read_trace_bag(tmp_path / "bag")[1], run.voltage_v)


def test_missing_topic_and_wrong_type_are_clear_errors(tmp_path):
    run = trace(0.0, 3)
    write_trace_bag(tmp_path / "bag", run.time_s, run.voltage_v, topic="wheel/piezo")
    with pytest.raises(TraceFormatError, match=r"no topic /piezo/voltage; .* /wheel/piezo"):
        read_trace_bag(tmp_path / "bag", "piezo/voltage")
    store = get_typestore(Stores.ROS2_JAZZY)
    other = tmp_path / "other"
    with Writer(other, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection("/piezo/voltage", "std_msgs/msg/Float64",
                                           typestore=store)
        msg = store.types["std_msgs/msg/Float64"](data=1.0)
        writer.write(connection, 1, store.serialize_cdr(msg, "std_msgs/msg/Float64"))
    with pytest.raises(TraceFormatError, match="has type std_msgs/msg/Float64, expected"):
        read_trace_bag(other, "piezo/voltage")
    with pytest.raises(TraceFormatError, match="0 friction_msgs/msg/PiezoVoltage topics"):
        read_trace_bag(other)
    with pytest.raises(FileNotFoundError):
        read_trace_bag(tmp_path / "absent")


def test_cli_prints_the_same_table_for_a_bag_and_the_equivalent_csv(tmp_path, capsys):
    paths = {}
    for name, slip, seed in (("zero", 0.0, 4), ("four", 4.0, 5), ("eight", 8.0, 6)):
        run = trace(slip, seed)
        paths[name] = tmp_path / f"{name}.csv"
        write_trace_csv(paths[name], run.time_s, run.voltage_v)
        # The bag holds exactly the samples the CSV holds (the CSV keeps 9 digits).
        write_trace_bag(tmp_path / name, *read_trace_csv(paths[name]), sample_rate_hz=1000.0)

    def table(kind: str) -> list[str]:
        inputs = {n: str(paths[n]) if kind == "csv" else str(tmp_path / n) for n in paths}
        code = main(["--reference", inputs["zero"], "--weight-lb", "100",
                     "--slip-reference", inputs["four"], "4",
                     "--slip-reference", inputs["eight"], "8",
                     "--bk-reference", inputs["four"], "-o", str(tmp_path / kind),
                     inputs["four"], inputs["eight"]])
        assert code == 0
        lines = capsys.readouterr().out.splitlines()
        return [lines[0]] + [line.split(None, 1)[1] for line in lines[2:]]  # drop file names

    from_csv, from_bag = table("csv"), table("bag")
    assert len(from_csv) == 5 and all(" ok" in row for row in from_csv[1:])
    assert from_bag == from_csv
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == [
        "eight_patch1.png", "eight_patch2.png", "four_patch1.png", "four_patch2.png"]

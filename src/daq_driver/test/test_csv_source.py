"""Streaming CSV source: flags NaN, saturated and gap rows, never loses a good sample."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from daq_driver.csv_source import REQUIRED_COLUMNS, CsvBatch, CsvSource
from daq_driver.errors import CsvSourceError
from daq_driver.sample_flags import SampleFlag

N_ROWS = 120
# column order differs from REQUIRED_COLUMNS and there are extra columns
HEADER = ["speed_mps", "mu_true", "time_s", "lateral_force_n", "vertical_accel_mps2",
          "note", "lateral_accel_mps2"]
DROPPED = (50, 51, 52)  # original sample indices missing from the file


def make_recording(path: Path) -> dict[int, dict[str, str]]:
    """Write a 400 Hz recording with faults; returns the rows written by original index."""
    rng = np.random.default_rng(3)
    rows: dict[int, dict[str, str]] = {}
    for i in range(N_ROWS):
        rows[i] = {
            "speed_mps": repr(13.4),
            "mu_true": "0.85",
            "time_s": repr(i / 400.0),
            "lateral_force_n": repr(float(1100 + 300 * rng.standard_normal())),
            "vertical_accel_mps2": repr(float(20 * rng.standard_normal())),
            "note": "x",
            "lateral_accel_mps2": repr(float(0.1 * rng.standard_normal())),
        }
    rows[10]["lateral_force_n"] = "nan"
    rows[20]["vertical_accel_mps2"] = ""
    rows[30]["lateral_force_n"] = "5000"  # beyond the 1000 lbf load cell
    rows[40]["lateral_accel_mps2"] = "not-a-number"
    rows[80]["time_s"] = ""  # a sample without timestamp: no false gap after it
    rows[95]["time_s"] = rows[94]["time_s"]  # repeated timestamp
    for i in DROPPED:
        del rows[i]
    lines = [",".join(HEADER)]
    for i, row in rows.items():
        fields = [row[c] for c in HEADER]
        if i == 70:
            fields = fields[:4]  # truncated line: the last three fields are missing
        lines.append(",".join(fields))
        if i == 60:
            lines.append("")  # blank line: not a sample
    path.write_text("\n".join(lines) + "\n")
    return rows


def read_all(path: Path, batch_size: int) -> tuple[list[CsvBatch], CsvSource]:
    with CsvSource(path, batch_size=batch_size) as source:
        return list(source), source


def joined(batches: list[CsvBatch], name: str) -> np.ndarray:
    return np.concatenate([getattr(b, name) for b in batches])


Recording = tuple[Path, dict[int, dict[str, str]]]


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Recording:
    path = tmp_path_factory.mktemp("csv") / "rec.csv"
    return path, make_recording(path)


def test_every_row_is_a_sample_with_the_right_flags(recording: Recording) -> None:
    path, rows = recording
    batches, source = read_all(path, batch_size=16)
    originals = list(rows)  # original index of each file row
    flags = joined(batches, "flags")
    assert len(flags) == len(rows) == N_ROWS - len(DROPPED)
    position = {orig: k for k, orig in enumerate(originals)}
    expected = np.zeros(len(rows), dtype=int)
    for orig in (10, 20, 40, 80):
        expected[position[orig]] |= SampleFlag.NON_FINITE
    expected[position[70]] |= SampleFlag.NON_FINITE  # truncated line
    expected[position[30]] |= SampleFlag.SATURATED
    expected[position[53]] |= SampleFlag.DROPOUT_BEFORE
    expected[position[95]] |= SampleFlag.TIME_NOT_INCREASING
    assert flags.tolist() == expected.tolist()
    assert sum(b.dropped_samples for b in batches) == len(DROPPED)
    assert source.stats.dropped_samples == 3 and source.stats.samples == len(rows)
    assert source.stats.non_finite_samples == 5 and source.stats.saturated_samples == 1
    assert source.stats.time_errors == 1


def test_values_are_kept_as_read(recording: Recording) -> None:
    path, rows = recording
    batches, _ = read_all(path, batch_size=16)
    force = joined(batches, "lateral_force_n")
    originals = list(rows)
    for k, orig in enumerate(originals):
        text = rows[orig]["lateral_force_n"]
        if orig == 10:
            assert np.isnan(force[k])  # the NaN is passed on, flagged
        else:
            assert force[k] == float(text)
    assert joined(batches, "lateral_force_n")[originals.index(30)] == 5000.0
    truncated = originals.index(70)
    assert joined(batches, "speed_mps")[truncated] == 13.4  # fields present are kept
    assert np.isnan(joined(batches, "vertical_accel_mps2")[truncated])


def test_batches_are_numbered_and_sized(recording: Recording) -> None:
    path, rows = recording
    batches, _ = read_all(path, batch_size=50)
    assert [b.seq for b in batches] == [0, 1, 2]
    assert [len(b) for b in batches] == [50, 50, len(rows) - 100]
    assert [b.first_sample for b in batches] == [0, 50, 100]


@settings(max_examples=25, deadline=None)
@given(st.integers(min_value=1, max_value=130))
def test_result_does_not_depend_on_batch_size(recording: Recording, batch_size: int) -> None:
    # gaps, NaN timestamps and batch boundaries coincide for some sizes
    path, _ = recording
    reference, _ = read_all(path, batch_size=N_ROWS)
    batches, source = read_all(path, batch_size=batch_size)
    assert joined(batches, "flags").tolist() == joined(reference, "flags").tolist()
    assert source.stats.dropped_samples == 3
    np.testing.assert_array_equal(joined(batches, "time_s"), joined(reference, "time_s"))


def test_gap_after_a_missing_timestamp(tmp_path: Path) -> None:
    path = tmp_path / "gap.csv"
    times = ["0", "0.0025", "", "0.01", "0.0125"]  # 0.0075 is missing; row 2 has no time
    lines = [",".join(REQUIRED_COLUMNS)] + [f"{t},1,0,0,10" for t in times]
    path.write_text("\n".join(lines) + "\n")
    batches, source = read_all(path, batch_size=2)
    flags = joined(batches, "flags")
    assert flags.tolist() == [0, 0, SampleFlag.NON_FINITE, SampleFlag.DROPOUT_BEFORE, 0]
    assert source.stats.dropped_samples == 1


def test_missing_column_is_named(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text("time_s,lateral_force_n,speed_mps,lateral_accel_mps2\n0,1,2,3\n")
    with pytest.raises(CsvSourceError, match=r"missing required column\(s\) "
                                             r"\['vertical_accel_mps2'\]"):
        CsvSource(path)
    with pytest.raises(CsvSourceError, match="cannot open"):
        CsvSource(tmp_path / "absent.csv")


def test_reads_what_the_exporter_writes(tmp_path: Path) -> None:
    from daq_driver.scenario_export import main

    out = tmp_path / "sim.csv"
    main(["--scenario", "skid_pad_30mph", "--duration", "3", "--output-csv", str(out)])
    batches, source = read_all(out, batch_size=400)
    assert source.stats.samples == 1200 and source.stats.dropped_samples == 0
    assert not np.any(joined(batches, "flags"))

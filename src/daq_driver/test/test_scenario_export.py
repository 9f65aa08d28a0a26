"""CSV export of a scenario and the pluggable-writer CLI."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.scenario_export import CSV_COLUMNS, OUTPUT_OPTIONS, export, main
from daq_driver.wheel_simulator import SimBatch, WheelSimulator, simulate


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_cli_writes_channels_and_ground_truth(tmp_path: Path) -> None:
    out = tmp_path / "run.csv"
    assert main(["--scenario", "skid_pad_50mph", "--duration", "2.5", "--seed", "7",
                 "--output-csv", str(out)]) == 0
    header, values = read_csv(out)
    assert header == list(CSV_COLUMNS)
    assert values.shape == (1000, len(CSV_COLUMNS))
    scenario = load_scenario(resolve_scenario("skid_pad_50mph")).with_duration(2.5)
    expected = simulate(scenario, seed=7)
    for j, name in enumerate(CSV_COLUMNS):
        assert values[:, j] == pytest.approx(getattr(expected, name), rel=1e-8, abs=1e-9)


def test_seed_option_changes_the_noise(tmp_path: Path) -> None:
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    main(["--scenario", "wet_to_slush", "--duration", "1", "--seed", "1", "--output-csv", str(a)])
    main(["--scenario", "wet_to_slush", "--duration", "1", "--seed", "2", "--output-csv", str(b)])
    force_a, force_b = read_csv(a)[1][:, 1], read_csv(b)[1][:, 1]
    assert np.abs(force_a - force_b).max() > 50.0


def test_cli_needs_an_output_and_a_known_scenario(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as excinfo:
        main(["--scenario", "skid_pad_30mph"])
    assert excinfo.value.code == 2
    assert "--output-csv" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--scenario", "nowhere", "--output-csv", "x.csv"])
    assert "not found" in capsys.readouterr().err


class Collector:
    """A writer that keeps what it gets, as an extra (e.g. MCAP) writer would."""

    def __init__(self) -> None:
        self.batches: list[SimBatch] = []
        self.closed = False

    def write(self, batch: SimBatch) -> None:
        self.batches.append(batch)

    def close(self) -> None:
        self.closed = True


def test_export_feeds_every_writer_every_chunk() -> None:
    scenario = load_scenario(resolve_scenario("skid_pad_40mph"))
    first, second = Collector(), Collector()
    total = export(WheelSimulator(scenario), [first, second], chunk_samples=1000)
    whole = simulate(scenario)
    assert total == len(whole) == sum(len(b) for b in first.batches)
    assert max(len(b) for b in first.batches) == 1000
    joined = SimBatch.concatenate(second.batches)
    assert np.array_equal(joined.lateral_force_n, whole.lateral_force_n)
    assert joined.position_m[-1] == pytest.approx(500.0, abs=0.1)


def test_output_options_map_flags_to_writers(tmp_path: Path) -> None:
    option = next(o for o in OUTPUT_OPTIONS if o.flag == "--output-csv")
    assert option.dest == "output_csv"
    writer = option.factory(tmp_path / "w.csv")
    writer.close()
    assert (tmp_path / "w.csv").read_text().strip() == ",".join(CSV_COLUMNS)

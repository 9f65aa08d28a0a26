"""Write a simulated scenario to files, chunk by chunk, and the command line to do it.

A writer is anything with ``write(batch: SimBatch)`` and ``close()``; the CLI builds one
writer per output option given (``OUTPUT_OPTIONS``), so another format (e.g. an MCAP bag)
plugs in by adding one :class:`OutputOption`.

    python -m daq_driver.scenario_export --scenario skid_pad_30mph --output-csv run.csv
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, TextIO

import numpy as np

from daq_driver.bag_io import McapBatchWriter
from daq_driver.errors import ScenarioError
from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.wheel_simulator import SimBatch, WheelSimulator

CSV_COLUMNS = (
    "time_s",
    "lateral_force_n",
    "lateral_accel_mps2",
    "vertical_accel_mps2",
    "speed_mps",
    "mu_true",
    "yaw_rate_radps",
    "steering_wheel_angle_rad",
)


class BatchWriter(Protocol):
    """Receives consecutive simulation chunks."""

    def write(self, batch: SimBatch) -> None: ...

    def close(self) -> None: ...


class CsvBatchWriter:
    """CSV with the DAQ channels, the ground-truth friction coefficient (``mu_true``) and
    the truck's yaw rate (``yaw_rate_radps``) and steering wheel angle
    (``steering_wheel_angle_rad``)."""

    def __init__(self, path: str | Path) -> None:
        self._file: TextIO = open(path, "w", encoding="utf-8")
        self._file.write(",".join(CSV_COLUMNS) + "\n")

    def write(self, batch: SimBatch) -> None:
        columns = np.column_stack([getattr(batch, name) for name in CSV_COLUMNS])
        np.savetxt(self._file, columns, fmt="%.9g", delimiter=",")

    def close(self) -> None:
        self._file.close()


@dataclass(frozen=True)
class OutputOption:
    """A command-line output: ``--flag PATH`` builds ``factory(PATH)``."""

    flag: str
    help: str
    factory: Callable[[Path], BatchWriter]

    @property
    def dest(self) -> str:
        return self.flag.lstrip("-").replace("-", "_")


OUTPUT_OPTIONS: tuple[OutputOption, ...] = (
    OutputOption("--output-csv", "write the channels and mu_true to this CSV", CsvBatchWriter),
    OutputOption("--output-bag", "write a rosbag2 MCAP bag: /friction_wheel/samples and "
                 "the ground-truth mu on /ground_truth/friction", McapBatchWriter),
)


def export(simulator: WheelSimulator, writers: Sequence[BatchWriter],
           chunk_samples: int = 4000) -> int:
    """Run the simulator to its end, handing every chunk to every writer; returns the
    number of samples written. Writers are not closed here."""
    total = 0
    while not simulator.finished:
        batch = simulator.next_batch(chunk_samples)
        for writer in writers:
            writer.write(batch)
        total += len(batch)
    return total


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="scenario_export", description="Simulate a friction-wheel scenario to files."
    )
    parser.add_argument("--scenario", required=True,
                        help="scenario YAML path or name of a shipped scenario")
    parser.add_argument("--duration", type=float,
                        help="run for this many seconds instead of the scenario's end")
    parser.add_argument("--seed", type=int, help="override the scenario seed")
    for option in OUTPUT_OPTIONS:
        parser.add_argument(option.flag, type=Path, metavar="PATH", help=option.help)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """CLI entry point; returns the process exit status (argparse exits on bad usage)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    chosen = [(o, getattr(args, o.dest)) for o in OUTPUT_OPTIONS if getattr(args, o.dest)]
    if not chosen:
        parser.error("give at least one output: " + ", ".join(o.flag for o in OUTPUT_OPTIONS))
    try:
        scenario = load_scenario(resolve_scenario(args.scenario))
        if args.duration is not None:
            scenario = scenario.with_duration(args.duration)
    except ScenarioError as exc:
        parser.error(str(exc))
    writers = [option.factory(path) for option, path in chosen]
    try:
        export(WheelSimulator(scenario, seed=args.seed), writers)
    finally:
        for writer in writers:
            writer.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

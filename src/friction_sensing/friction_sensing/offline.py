"""Offline runner: CSV in, friction estimate CSV out, optional plot.

``offline --params-file config/friction.yaml --input run.csv --output out.csv
[--plot out.png] [--batch-size N]``

The input CSV has a header with at least the columns ``INPUT_COLUMNS`` (extra columns are
ignored; an optional integer ``flags`` column carries the friction_msgs FLAG_* bits:
SATURATED 1, NON_FINITE 2 and UNCOMPENSATED 8 make a sample bad, DROPOUT_BEFORE 4 and
TIME_NOT_INCREASING 16 are informational; an empty flags field counts as SATURATED; empty
or ``nan`` data fields are bad samples). The run is ``pipeline.FrictionPipeline``, i.e.
exactly the three node stages in sequence. The output has one row per input sample:
``time_s, mu, low_friction``, where mu is ``nan`` on samples that are not valid
(too slow, too many bad force samples, or during start-up) and low_friction is 0/1.
Errors in the arguments, the parameters file or the input give a one-line message on
stderr and exit code 2.
"""

import argparse
from collections.abc import Sequence
import csv
from pathlib import Path
import sys

import numpy as np

from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.errors import FrictionSensingError, InputDataError
from friction_sensing.pipeline import FrictionPipeline, PipelineOutput
from friction_sensing.pipeline_config import PipelineConfig

INPUT_COLUMNS = (
    'time_s',
    'lateral_force_n',
    'lateral_accel_mps2',
    'vertical_accel_mps2',
    'speed_mps',
)
FLAGS_COLUMN = 'flags'
OUTPUT_COLUMNS = ('time_s', 'mu', 'low_friction')
EXIT_USAGE = 2
_ARRAY_FIELDS = ('filtered_force_n', 'mu', 'mu_sigma', 'low_friction', 'valid')


def read_input_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read the input columns (and ``flags`` if present) of a CSV file."""
    try:
        with open(path, newline='', encoding='utf-8') as stream:
            header = next(csv.reader(stream), None)
    except OSError as error:
        raise InputDataError(f'cannot read input file {path}: {error.strerror}') from None
    if header is None:
        raise InputDataError(f'input file {path} is empty')
    names = [name.strip() for name in header]
    missing = [column for column in INPUT_COLUMNS if column not in names]
    if missing:
        raise InputDataError(f'input file {path} lacks column(s): {", ".join(missing)}')
    wanted = list(INPUT_COLUMNS) + ([FLAGS_COLUMN] if FLAGS_COLUMN in names else [])
    usecols = [names.index(column) for column in wanted]
    try:
        table = _read_table(path, usecols)
    except ValueError as error:
        raise InputDataError(f'input file {path} is malformed: {error}') from None
    columns = {column: table[:, i] for i, column in enumerate(wanted)}
    if FLAGS_COLUMN in columns:
        flags = columns[FLAGS_COLUMN]
        columns[FLAGS_COLUMN] = np.where(np.isfinite(flags), flags, 1).astype(np.int64)
    return columns


def _read_table(path: str | Path, usecols: list[int]) -> np.ndarray:
    """Numeric columns of a CSV; the fast parser first, the one that accepts empty
    fields (read as nan) if that fails."""
    try:
        return np.loadtxt(path, delimiter=',', skiprows=1, usecols=usecols, ndmin=2)
    except ValueError:
        return np.genfromtxt(
            path, delimiter=',', skip_header=1, usecols=usecols, invalid_raise=True, ndmin=2
        )


def run_pipeline(
    config: PipelineConfig, columns: dict[str, np.ndarray], batch_size: int
) -> PipelineOutput:
    """Run the pipeline over the columns in batches and join the outputs."""
    pipeline = FrictionPipeline(config)
    n = columns['time_s'].shape[0]
    flags = columns.get(FLAGS_COLUMN)
    parts = []
    for start in range(0, n, batch_size):
        batch = slice(start, start + batch_size)
        parts.append(
            pipeline.process(
                columns['lateral_force_n'][batch],
                columns['lateral_accel_mps2'][batch],
                columns['vertical_accel_mps2'][batch],
                columns['speed_mps'][batch],
                None if flags is None else flags[batch],
            )
        )
    if not parts:
        empty = np.zeros(0)
        return PipelineOutput(empty, empty, empty, np.zeros(0, np.uint8), np.zeros(0, bool), [])
    return PipelineOutput(
        *(np.concatenate([getattr(p, name) for p in parts]) for name in _ARRAY_FIELDS),
        events=[event for p in parts for event in p.events],
    )


def write_output_csv(path: str | Path, time_s: np.ndarray, output: PipelineOutput) -> None:
    """Write ``time_s, mu, low_friction`` with one row per sample."""
    mu = np.where(output.valid, output.mu, np.nan)
    rows = np.char.add(
        np.char.add(np.char.mod('%.6f,', time_s), np.char.mod('%.6f,', mu)),
        np.char.mod('%d', output.low_friction),
    )
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(','.join(OUTPUT_COLUMNS) + '\n')
        if rows.size:
            stream.write('\n'.join(rows.tolist()) + '\n')


def plot_run(path: str | Path, columns: dict[str, np.ndarray], output: PipelineOutput) -> None:
    """Save a PNG with raw and filtered force, mu and the low-friction decision."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    time = columns['time_s']
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 8))
    axes[0].plot(time, columns['lateral_force_n'], lw=0.3, color='0.6', label='raw force')
    axes[0].plot(time, output.filtered_force_n, lw=1.0, label='filtered force')
    axes[0].set_ylabel('lateral force [N]')
    axes[0].legend(loc='upper right')
    mu = np.where(output.valid, output.mu, np.nan)
    axes[1].plot(time, mu, lw=1.0)
    axes[1].set_ylabel('mu [-]')
    axes[2].step(time, output.low_friction, where='post')
    axes[2].set_ylabel('low friction')
    axes[2].set_xlabel('time [s]')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='offline', description='Estimate tire-road friction from a recorded CSV run.'
    )
    parser.add_argument('--params-file', required=True, help='ROS 2 parameters YAML')
    parser.add_argument('--input', required=True, help='input CSV')
    parser.add_argument('--output', required=True, help='output CSV')
    parser.add_argument('--plot', help='optional PNG plot')
    parser.add_argument('--batch-size', type=int, default=4096, help='samples per batch')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    if args.batch_size < 1:
        sys.stderr.write('offline: error: --batch-size must be >= 1\n')
        return EXIT_USAGE
    try:
        config = load_pipeline_config(args.params_file)
        columns = read_input_csv(args.input)
        output = run_pipeline(config, columns, args.batch_size)
        write_output_csv(args.output, columns['time_s'], output)
        if args.plot:
            plot_run(args.plot, columns, output)
    except FrictionSensingError as error:
        sys.stderr.write(f'offline: error: {error}\n')
        return EXIT_USAGE
    except OSError as error:
        sys.stderr.write(f'offline: error: {error}\n')
        return EXIT_USAGE
    return 0

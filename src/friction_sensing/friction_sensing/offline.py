"""Offline runner: a recorded run in, friction estimate CSV out, optional plot.

``offline --params-file config/friction.yaml --input run.csv --output out.csv
[--plot out.png] [--batch-size N] [--topic T]``

The input is a CSV file or a rosbag2 (a directory or ``.mcap`` file) holding
friction_msgs/WheelSamples (``--topic``: which, if there are several). The CSV has a
header with at least the columns ``INPUT_COLUMNS`` (extra columns are ignored; an
optional integer ``flags`` column carries the friction_msgs FLAG_* bits: SATURATED 1,
NON_FINITE 2 and UNCOMPENSATED 8 make a sample bad, DROPOUT_BEFORE 4 and
TIME_NOT_INCREASING 16 are informational; an empty flags field counts as SATURATED; empty
or ``nan`` data fields are bad samples; an optional ``yaw_rate_radps`` column, rad/s positive
left, feeds ``steering.curvature_source: yaw_rate``, a ``steering_wheel_angle_rad`` column,
rad counter-clockwise positive, ``steering_angle``, an empty or ``nan`` field falling back
to the accelerometer; a bag's WheelSamples carry neither). The run is
``pipeline.FrictionPipeline``, i.e. exactly the three node stages in sequence. The output
has one row per input sample: ``time_s, mu, low_friction``, where mu is ``nan`` on samples
that are not valid (too slow, too many bad force samples, or during start-up) and
low_friction is 0/1.
Errors in the arguments, the parameters file or the input give a one-line message on
stderr and exit code 2; a parameters section that names no pipeline node is a warning."""

import argparse
import codecs
from collections.abc import Sequence
import csv
from pathlib import Path
import sys

import numpy as np

from friction_sensing.config_loader import (
    NODES,
    pipeline_config_from_parameters,
    read_parameters_file,
    unknown_sections,
)
from friction_sensing.errors import ConfigError, FrictionSensingError, InputDataError
from friction_sensing.numeric_csv import parse_table
from friction_sensing.pipeline import FLAG_SATURATED, FrictionPipeline, PipelineOutput
from friction_sensing.pipeline_config import PipelineConfig

INPUT_COLUMNS = (
    'time_s',
    'lateral_force_n',
    'lateral_accel_mps2',
    'vertical_accel_mps2',
    'speed_mps',
)
FLAGS_COLUMN = 'flags'
YAW_RATE_COLUMN = 'yaw_rate_radps'
STEERING_ANGLE_COLUMN = 'steering_wheel_angle_rad'
SOURCE_COLUMNS = {'yaw_rate': YAW_RATE_COLUMN, 'steering_angle': STEERING_ANGLE_COLUMN}
"""The input column of each ``steering.curvature_source`` but the accelerometer."""
OUTPUT_COLUMNS = ('time_s', 'mu', 'low_friction')
BAG_SUFFIXES = ('.mcap', '.db3')
EXIT_USAGE = 2
DEFAULT_BATCH_SIZE = 65536
_ARRAY_FIELDS = ('filtered_force_n', 'mu', 'mu_sigma', 'low_friction', 'valid')
_OUTPUT_ROW = '%.6f,%.6f,%d\n'
_BAG_COLUMNS = (*INPUT_COLUMNS[1:], FLAGS_COLUMN)  # RecordedBatch fields


def read_input(path: str | Path, topic: str = '') -> dict[str, np.ndarray]:
    """The input columns of a CSV file, or of a rosbag2 directory or ``.mcap`` file."""
    if Path(path).is_dir() or Path(path).suffix in BAG_SUFFIXES:
        return read_input_bag(path, topic)
    return read_input_csv(path)


def read_input_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read the input columns (and ``flags`` if present) of a CSV file."""
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise InputDataError(f'cannot read input file {path}: {error.strerror}') from None
    data = data.removeprefix(codecs.BOM_UTF8)
    if not data.isascii():
        try:
            data.decode('utf-8')
        except UnicodeDecodeError as error:
            raise InputDataError(
                f'input file {path} is not a UTF-8 text CSV file '
                f'(byte 0x{data[error.start]:02x} at offset {error.start})'
            ) from None
    if b'\0' in data:
        raise InputDataError(f'input file {path} is not a text CSV file (it holds NUL bytes)')
    if not data or data.isspace():
        raise InputDataError(f'input file {path} is empty')
    if b'\r' in data:
        data = data.replace(b'\r\n', b'\n').replace(b'\r', b'\n')
    header, _, body = data.partition(b'\n')
    names = [name.strip() for name in next(csv.reader([header.decode('utf-8')]))]
    missing = [column for column in INPUT_COLUMNS if column not in names]
    if missing:
        raise InputDataError(f'input file {path} lacks column(s): {", ".join(missing)}')
    if not body or body.isspace():
        raise InputDataError(f'input file {path} has a header but no samples')
    optional = (FLAGS_COLUMN, *SOURCE_COLUMNS.values())
    wanted = list(INPUT_COLUMNS) + [c for c in optional if c in names]
    try:
        table = parse_table(body, names, [names.index(c) for c in wanted], first_line=2)
    except InputDataError as error:
        raise InputDataError(f'input file {path}: {error}') from None
    columns = {column: table[:, i] for i, column in enumerate(wanted)}
    if FLAGS_COLUMN in columns:
        columns[FLAGS_COLUMN] = _flags(path, columns[FLAGS_COLUMN])
    return columns


def _flags(path: str | Path, flags: np.ndarray) -> np.ndarray:
    """Integer flags; an empty field counts as FLAG_SATURATED."""
    finite = np.isfinite(flags)
    bad = np.flatnonzero(finite & ((flags != np.round(flags)) | (flags < 0) | (flags > 255)))
    if bad.size:
        raise InputDataError(
            f'input file {path}: sample {bad[0] + 1}: flags {flags[bad[0]]:g} is not an '
            'integer 0-255'
        )
    return np.where(finite, flags, FLAG_SATURATED).astype(np.int64)


def read_input_bag(path: str | Path, topic: str = '') -> dict[str, np.ndarray]:
    """The friction_msgs/WheelSamples of a bag as input columns; a sample's time is its
    message's stamp plus its index over the sample rate."""
    try:
        from daq_driver.bag_io import read_wheel_samples
        from daq_driver.errors import DaqError
    except ImportError as error:
        raise InputDataError(f'reading bag {path} needs daq_driver and rosbags: {error}') from None

    parts: dict[str, list[np.ndarray]] = {column: [] for column in ('time_s', *_BAG_COLUMNS)}
    try:
        for batch in read_wheel_samples(path, topic):
            n = len(batch.lateral_force_n)
            parts['time_s'].append(batch.stamp_s + np.arange(n) / batch.sample_rate)
            for column in _BAG_COLUMNS:
                parts[column].append(np.asarray(getattr(batch, column)))
    except DaqError as error:
        raise InputDataError(str(error)) from None
    if not parts['time_s']:
        raise InputDataError(f'bag {path} holds no WheelSamples message')
    columns = {column: np.concatenate(arrays) for column, arrays in parts.items()}
    columns[FLAGS_COLUMN] = columns[FLAGS_COLUMN].astype(np.int64)
    return columns


def run_pipeline(
    config: PipelineConfig, columns: dict[str, np.ndarray], batch_size: int
) -> PipelineOutput:
    """Run the pipeline over the columns in batches and join the outputs."""
    pipeline = FrictionPipeline(config)
    n = columns['time_s'].shape[0]
    flags = columns.get(FLAGS_COLUMN)
    yaw = columns.get(YAW_RATE_COLUMN)
    angle = columns.get(STEERING_ANGLE_COLUMN)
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
                None if yaw is None else yaw[batch],
                None if angle is None else angle[batch],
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
    values: list[object] = [None] * (3 * time_s.size)
    values[0::3] = time_s.tolist()
    values[1::3] = mu.tolist()
    values[2::3] = output.low_friction.tolist()
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(','.join(OUTPUT_COLUMNS) + '\n')
        stream.write(_OUTPUT_ROW * time_s.size % tuple(values))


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
    parser.add_argument(
        '--input', required=True, help='input CSV, rosbag2 directory or .mcap file'
    )
    parser.add_argument('--topic', default='', help='WheelSamples topic of a bag input')
    parser.add_argument('--output', required=True, help='output CSV')
    parser.add_argument('--plot', help='optional PNG plot')
    parser.add_argument(
        '--batch-size', type=int, default=DEFAULT_BATCH_SIZE, help='samples per batch'
    )
    return parser


def load_config(path: str) -> PipelineConfig:
    """The pipeline configuration of a parameters file; a section that names none of the
    pipeline's nodes gets a warning, a file with no section of theirs is an error."""
    document = read_parameters_file(path)
    unknown = unknown_sections(document)
    known = ', '.join(('/**', *NODES))
    if document == {} or (unknown and len(unknown) == len(document)):
        raise ConfigError(
            f'parameters file {path} has no section of the friction pipeline '
            f'(found: {", ".join(unknown) or "none"}; known: {known})'
        )
    if unknown:
        sys.stderr.write(
            f'offline: warning: parameters file {path}: ignored section(s) '
            f'{", ".join(unknown)}: not nodes of the friction pipeline ({known})\n'
        )
    return pipeline_config_from_parameters(document)


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    if args.batch_size < 1:
        sys.stderr.write('offline: error: --batch-size must be >= 1\n')
        return EXIT_USAGE
    try:
        config = load_config(args.params_file)
        columns = read_input(args.input, args.topic)
        source = config.steering.curvature_source
        if source in SOURCE_COLUMNS and SOURCE_COLUMNS[source] not in columns:
            sys.stderr.write(
                f'offline: warning: steering.curvature_source is {source} but the input has '
                f'no {SOURCE_COLUMNS[source]} column: the lateral accelerometer is used\n'
            )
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

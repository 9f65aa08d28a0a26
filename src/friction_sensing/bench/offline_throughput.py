"""Throughput of the friction pipeline on 10 minutes of synthetic 400 Hz data.

Prints samples/s for the pipeline alone (per filter type), for the CSV reading and
writing alone, and for the offline command end to end (CSV in, CSV out), each over
``--repeat`` runs. One core: ``taskset -c 0 python bench/offline_throughput.py``.
``--write-csv PATH`` only writes the synthetic run, as input for timing the installed
command from outside.
"""

import argparse
from dataclasses import replace
from pathlib import Path
import statistics
import sys
import tempfile
import time

import numpy as np
from scipy.signal import butter, sosfilt

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from friction_sensing.offline import (
    DEFAULT_BATCH_SIZE,
    main,
    read_input_csv,
    run_pipeline,
    write_output_csv,
)
from friction_sensing.pipeline_config import FILTER_TYPES, FilterConfig, PipelineConfig

SAMPLE_RATE_HZ = 400.0
DURATION_S = 600.0


def synthetic_run(seed: int = 0) -> dict[str, np.ndarray]:
    """Friction steps, road vibration, steering and sensor noise (not a vehicle model)."""
    rng = np.random.default_rng(seed)
    n = int(DURATION_S * SAMPLE_RATE_HZ)
    time_s = np.arange(n) / SAMPLE_RATE_HZ
    mu = np.where((time_s // 60) % 2 == 0, 0.8, 0.3)
    vibration = sosfilt(
        butter(2, [5, 20], 'band', fs=SAMPLE_RATE_HZ, output='sos'), rng.standard_normal(n)
    )
    vibration /= vibration.std()
    steering = sosfilt(
        butter(2, [0.05, 0.5], 'band', fs=SAMPLE_RATE_HZ, output='sos'), rng.standard_normal(n)
    )
    steering *= 1.0 / steering.std()
    force = 1500.0 * mu * (1.0 - 0.1 * vibration) + 60.0 * steering
    force += 20.0 * rng.standard_normal(n)
    return {
        'time_s': time_s,
        'lateral_force_n': force,
        'lateral_accel_mps2': steering + 0.05 * rng.standard_normal(n),
        'vertical_accel_mps2': 9.81 + 3.0 * vibration + 0.1 * rng.standard_normal(n),
        'speed_mps': np.full(n, 15.0),
    }


def write_csv(path: Path, columns: dict[str, np.ndarray]) -> None:
    names = list(columns)
    np.savetxt(
        path,
        np.column_stack([columns[c] for c in names]),
        delimiter=',',
        header=','.join(names),
        comments='',
        fmt='%.6f',
    )


def rate(label: str, n: int, runs: list[tuple[float, float]]) -> None:
    """Samples/s over the wall clock and over this process's CPU time, median of the runs
    (the wall figure is the one that counts on an idle core; the CPU figure is less moved
    by other processes on a shared one)."""
    wall = ', '.join(f'{n / w:,.0f}' for w, _ in runs)
    print(
        f'{label:28s}: {n / statistics.median(w for w, _ in runs):10,.0f} samples/s wall, '
        f'{n / statistics.median(c for _, c in runs):10,.0f} per CPU second (wall runs: {wall})'
    )


def timed(function, repeat: int) -> list[tuple[float, float]]:
    """(wall, CPU) seconds of each of ``repeat`` calls."""
    runs = []
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        function()
        runs.append((time.perf_counter() - wall, time.process_time() - cpu))
    return runs


def main_bench(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=3, help='runs of each measurement')
    parser.add_argument('--write-csv', type=Path, help='only write the synthetic run here')
    args = parser.parse_args(argv)
    columns = synthetic_run()
    if args.write_csv:
        write_csv(args.write_csv, columns)
        return
    n = columns['time_s'].shape[0]
    for filter_type in FILTER_TYPES:
        config = replace(PipelineConfig(), filter=FilterConfig(filter_type=filter_type))
        rate(
            f'pipeline {filter_type}',
            n,
            timed(
                lambda config=config: run_pipeline(config, columns, DEFAULT_BATCH_SIZE),
                args.repeat,
            ),
        )
    params = Path(__file__).resolve().parents[1] / 'config' / 'friction.yaml'
    with tempfile.TemporaryDirectory() as folder:
        source, target = Path(folder) / 'run.csv', Path(folder) / 'out.csv'
        write_csv(source, columns)
        output = run_pipeline(PipelineConfig(), columns, DEFAULT_BATCH_SIZE)
        rate('read CSV', n, timed(lambda: read_input_csv(source), args.repeat))
        rate(
            'write CSV',
            n,
            timed(lambda: write_output_csv(target, columns['time_s'], output), args.repeat),
        )
        argv_offline = [
            '--params-file',
            str(params),
            '--input',
            str(source),
            '--output',
            str(target),
        ]
        codes = []
        rate(
            'offline command end to end',
            n,
            timed(lambda: codes.append(main(argv_offline)), args.repeat),
        )
        print(f'offline command exit codes: {codes} ({n} samples per run)')


if __name__ == '__main__':
    main_bench()

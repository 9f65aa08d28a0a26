"""Throughput of the friction pipeline on 10 minutes of synthetic 400 Hz data.

Prints samples/s for the pipeline alone (per filter type) and for the offline command
(CSV read, pipeline, CSV write). Run: python bench/offline_throughput.py
"""

from dataclasses import replace
from pathlib import Path
import sys
import tempfile
import time

import numpy as np
from scipy.signal import butter, sosfilt

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from friction_sensing.offline import main, run_pipeline
from friction_sensing.pipeline_config import FILTER_TYPES, FilterConfig, PipelineConfig

SAMPLE_RATE_HZ = 400.0
DURATION_S = 600.0
BATCH = 4096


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


def main_bench() -> None:
    columns = synthetic_run()
    n = columns['time_s'].shape[0]
    for filter_type in FILTER_TYPES:
        config = replace(PipelineConfig(), filter=FilterConfig(filter_type=filter_type))
        start = time.perf_counter()
        run_pipeline(config, columns, BATCH)
        elapsed = time.perf_counter() - start
        print(f'pipeline {filter_type:12s}: {n / elapsed:12,.0f} samples/s')
    params = Path(__file__).resolve().parents[1] / 'config' / 'friction.yaml'
    with tempfile.TemporaryDirectory() as folder:
        source = Path(folder) / 'run.csv'
        names = list(columns)
        np.savetxt(
            source,
            np.column_stack([columns[c] for c in names]),
            delimiter=',',
            header=','.join(names),
            comments='',
            fmt='%.6f',
        )
        start = time.perf_counter()
        code = main(
            [
                '--params-file',
                str(params),
                '--input',
                str(source),
                '--output',
                str(Path(folder) / 'out.csv'),
            ]
        )
        elapsed = time.perf_counter() - start
    print(
        f'offline command (exit {code}): {n / elapsed:12,.0f} samples/s '
        f'({n} samples, {elapsed:.2f} s)'
    )


if __name__ == '__main__':
    main_bench()

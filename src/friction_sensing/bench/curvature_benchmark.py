"""Steering compensation by the lateral accelerometer against the yaw rate and the steering
wheel angle (report §2.2).

On the daq_driver simulator's truck with body roll (``TruckResponse``: the lateral
accelerometer tilts with the body, the yaw-rate gyro and the steering wheel do not),
prints for each variant of the steering stage (``--only TEXT``: those whose name holds
TEXT):

1. ``false``: false low-friction decisions per hour of dry driving (long_dry_drive: lane
   changes, curves, speed changes, bumps) at 10 and 20 mph, and the share of valid time;
2. ``delay``: the decision delay on the skid pad and dry -> packed snow transitions
   (friction_benchmark's definition: from the midpoint of the transition zone) and the
   false low decisions on their dry approach;
3. ``causes``: false decisions of the yaw-rate variant with the truck's gain at 10 and 20
   mph with one cause taken out at a time.

All figures come from the project's simulator. Run from the workspace root:

    source scripts/env.sh
    nice python src/friction_sensing/bench/curvature_benchmark.py [--quick]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))

import friction_benchmark as fb

from daq_driver.scenario_model import TruckResponse
from daq_driver.wheel_simulator import WheelParameters
from friction_sensing.pipeline_config import PipelineConfig

SPEEDS_MPH = (10, 20)
DELAY_SPEEDS_MPH = (10, 20, 30, 40, 50)
CAUSES_VARIANT = 'yaw rate, F / (1 + k r / v), k0'
"""The variant of the ``causes`` section (the start of its name)."""
TRUCK = TruckResponse(roll_gradient_rad_per_mps2=0.009)
"""About 5 degrees of body roll per g, a loaded heavy truck."""


def truck_gain_m(wheel: WheelParameters) -> float:
    """k [m] of the simulator's wheel: F = F0 (1 + k kappa), k = sensitivity * lever /
    slip angle (the relative model's gain, section 2.2)."""
    return wheel.slip_sensitivity * wheel.wheel_lever_m / wheel.slip_angle_rad


def variants(config: PipelineConfig) -> dict[str, PipelineConfig]:
    """The steering stages compared; the defaults of config/friction.yaml otherwise."""
    k = truck_gain_m(WheelParameters())

    def steering(**changes: object) -> PipelineConfig:
        return replace(config, steering=replace(config.steering, **changes))

    curvature = {'curvature_source': 'yaw_rate', 'model': 'relative',
                 'scale_time_constant_s': 600.0}
    return {
        'accelerometer (defaults)': config,
        'yaw rate, additive s * r v': steering(curvature_source='yaw_rate'),
        'yaw rate, F / (1 + k r / v), k learned from 0': steering(**curvature),
        f'yaw rate, F / (1 + k r / v), k0 = {k:.1f} m': steering(**curvature,
                                                                 initial_gain_m=k),
        f'steering angle, F / (1 + k kappa), k0 = {k:.1f} m': steering(
            **curvature | {'curvature_source': 'steering_angle'}, initial_gain_m=k),
        f'... k0 = {k:.1f} m, no steering gate': steering(**curvature, initial_gain_m=k,
                                                          gate_relative=0.0),
    }


def false_rows(configs: dict[str, PipelineConfig], seeds: int, duration_s: float,
               base: fb.Scenario) -> list[list[object]]:
    rows = []
    for name, config in configs.items():
        result = fb.false_section(config, seeds, duration_s, SPEEDS_MPH, ice_seeds=0,
                                  keep_s=0.0, dry_base=base)
        cells: list[object] = [name]
        for mph in SPEEDS_MPH:
            count, hours, _ = result.per_speed[mph]
            cells += [count, f'{count / hours:.1f}', f'{100 * result.valid[mph]:.1f}']
        rows.append(cells)
    return rows


def false_table(configs: dict[str, PipelineConfig], seeds: int, duration_s: float) -> None:
    print(f'\n== 1. False low decisions on dry road (long_dry_drive with body roll, {seeds} '
          f'seeds x {duration_s / 3600:.2f} h per speed) ==')
    base = replace(fb.scenario('long_dry_drive'), truck=TRUCK)
    headers = ['steering stage']
    for mph in SPEEDS_MPH:
        headers += [f'{mph} mph false', 'per h', '% valid']
    print(fb.table(headers, false_rows(configs, seeds, duration_s, base)))


def delay_table(configs: dict[str, PipelineConfig], seeds: int,
                speeds: Sequence[int]) -> None:
    print(f'\n== 2. Decision delay from the transition-zone midpoint, ms (p95 of {seeds} '
          'seeds; skid pad and dry -> packed snow, body roll) and false low decisions on '
          'their dry approach ==')
    rows = []
    for name, config in configs.items():
        result = fb.delay_section(config, seeds, speeds, fb.TARGET_TRANSITIONS, keep=False,
                                  truck=TRUCK)
        cells: list[object] = [name]
        for key in fb.TARGET_TRANSITIONS:
            cells.append(' '.join(fb.fmt_ms(fb.percentile(result.delays[(key, mph)], 95))
                                  for mph in speeds))
        cells.append(sum(result.lows_before.values()))
        rows.append(cells)
    mph = '/'.join(str(m) for m in speeds)
    print(fb.table(['steering stage', f'skid pad p95 @ {mph} mph',
                    f'packed snow p95 @ {mph} mph', 'dry lows before'], rows))


def causes_table(name: str, config: PipelineConfig, seeds: int, duration_s: float) -> None:
    print(f'\n== 3. What is left at 10 and 20 mph with "{name}" ({seeds} seeds x '
          f'{duration_s / 3600:.2f} h per row) ==')
    dry = replace(fb.scenario('long_dry_drive'), truck=TRUCK)
    bases = {
        'long_dry_drive': dry,
        'no lane changes': replace(dry, lane_changes=()),
        'no curves': replace(dry, curves=()),
        'no speed changes': replace(dry, speed_changes=()),
        'no bumps': replace(dry, bumps=()),
        'rough road only': replace(dry, lane_changes=(), curves=(), speed_changes=(),
                                   bumps=()),
    }
    rows = []
    for label, base in bases.items():
        rows += [[label, *row[1:]] for row in false_rows({name: config}, seeds, duration_s,
                                                         base)]
    headers = ['long_dry_drive variant']
    for mph in SPEEDS_MPH:
        headers += [f'{mph} mph false', 'per h', '% valid']
    print(fb.table(headers, rows))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='10 min per seed, 5 seeds')
    parser.add_argument('--params-file', type=Path, default=fb.DEFAULT_PARAMS)
    parser.add_argument('--sections', default='false,delay,causes')
    parser.add_argument('--only', help='the variants whose name contains this text')
    args = parser.parse_args(argv)
    sections = set(args.sections.split(','))
    config = fb.load_pipeline_config(args.params_file)
    configs = {name: variant for name, variant in variants(config).items()
               if args.only is None or args.only in name}
    duration_s = 600.0 if args.quick else 3600.0
    seeds = 1 if args.quick else 2
    started = time.perf_counter()
    print(f'curvature benchmark (figures from the project\'s simulator): params '
          f'{args.params_file}, body roll {TRUCK.roll_gradient_rad_per_mps2} rad/(m/s^2) '
          f'at {TRUCK.roll_hz} Hz, damping {TRUCK.roll_damping}; gyro: '
          f'{TRUCK.yaw_response_hz} Hz response, {TRUCK.gyro_noise_std_radps} rad/s noise')
    if 'false' in sections:
        false_table(configs, seeds, duration_s)
    if 'delay' in sections:
        delay_table(configs, 5 if args.quick else 20, DELAY_SPEEDS_MPH)
    if 'causes' in sections:
        # the yaw rate with the truck's k and the steering gate, if selected
        name = next((name for name in configs if name.startswith(CAUSES_VARIANT)), None)
        if name is not None:
            causes_table(name, configs[name], seeds, duration_s)
    print(f'\nbenchmark time {time.perf_counter() - started:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""What bounds the low-friction decision on the held-out worlds (simulated; issue 14).

Sections (``--sections``, all by default):

- ``threshold``: the change detector's alarm level (``weighted_threshold``) times each of
  ``--scales``; per scale the held-out rows of ``held_out_benchmark``: false lows per hour
  of dry driving per roughness class (10-50 mph pooled), the p95 delays into and out of
  low friction (dry -> packed snow; and how many of all the delay rows meet their target);
- ``gamma``: the fused filter's variance gain from long-run statistics (eq. 1.7: "the
  statistics and the mean value over a long period of time"): the Hann mean regressed on
  the unit-gain variance term, per block of samples, each less its centred 10 s moving mean,
  gamma = -cov / var, beside the gain of zero mean error (needs the true mu, so not
  available on a truck; interpolated from gamma 0, 1, 2, 3);
- ``contact``: the samples without wheel contact (the simulator's normal force is 0) and
  the next ``CONTACT_AFTER_M`` of road removed from the force (NaN), an oracle no sensor
  gives: what a perfect contact-loss detector would leave;
- ``preload``: the dashpot preload as drawn, 1800 N (the top of the drawn range) and
  2500 N.

The last three run long_dry_drive at ``--mph`` on each held-out world (and the nominal
world). All figures come from the simulator. Run from the workspace root:

    source scripts/env.sh
    nice python src/friction_sensing/bench/decision_frontier.py [--scales 1 2 4 8 16]
        [--worlds 9] [--seeds 2] [--dry-minutes 20] [--sections threshold,gamma,...]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import replace
import datetime
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))

from friction_benchmark import (
    DEFAULT_PARAMS,
    SPEEDS_MPH,
    TRANSITIONS,
    at_speed,
    fmt_ms,
    percentile,
    rising_edges,
    run_pipeline,
    scenario,
    steady_mask,
    table,
)
from held_out_benchmark import (
    CLASSES,
    SplitResult,
    delay_target_ms,
    run_delays,
    run_dry,
    with_gain,
    world_config,
)
import numpy as np

from daq_driver.wheel_simulator import SimBatch, simulate
from daq_driver.world_family import NOMINAL_WORLD, world
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.pipeline_config import PipelineConfig

SECTIONS = ('threshold', 'gamma', 'contact', 'preload')
FAST_SPEEDS_MPH = (20, 30, 40, 50)
GAINS = (0.0, 1.0, 2.0, 3.0)
BLOCK_S = 0.15
DETREND_S = 10.0
CONTACT_AFTER_M = 0.75
"""Road after a contact loss also removed by the oracle (3 x the contact recovery length)."""
PRELOADS_N = (1800.0, 2500.0)


def at_scale(config: PipelineConfig, scale: float) -> PipelineConfig:
    """The configuration with the detector's alarm level times ``scale``."""
    d = config.detector
    return replace(config, detector=replace(d, weighted_threshold=scale * d.weighted_threshold))


def frontier_row(scale: float, config: PipelineConfig, result: SplitResult) -> list[str]:
    per_class = []
    for klass in CLASSES:
        cells = [result.dry[(klass, mph)] for mph in SPEEDS_MPH if (klass, mph) in result.dry]
        hours = sum(c[2] for c in cells) / 3600.0
        per_class.append(f'{sum(c[0] for c in cells) / hours:.0f}' if hours else '-')
    into = [percentile(result.delay_in[('packed_snow', mph)], 95) for mph in FAST_SPEEDS_MPH]
    out = [percentile(result.delay_out[('packed_snow', mph)], 95) for mph in FAST_SPEEDS_MPH]
    met = sum(percentile(getattr(result, which)[(key, mph)], 95) <= delay_target_ms(mph)
              and (which == 'delay_out' or result.pre_low[(key, mph)] == 0)
              for which in ('delay_in', 'delay_out') for key in TRANSITIONS
              for mph in SPEEDS_MPH)
    return [f'{scale:g}', f'{config.detector.weighted_threshold:g}', *per_class,
            ' '.join(fmt_ms(v) for v in into), ' '.join(fmt_ms(v) for v in out),
            f'{met} of {2 * len(TRANSITIONS) * len(SPEEDS_MPH)}']


def threshold_section(base: PipelineConfig, args: argparse.Namespace) -> None:
    rows = []
    started = time.perf_counter()
    for scale in args.scales:
        config = at_scale(base, scale)
        result = SplitResult([world('held_out', i) for i in range(args.worlds)])
        run_delays(result, config, args.seeds)
        run_dry(result, config, 60.0 * args.dry_minutes)
        rows.append(frontier_row(scale, config, result))
        print(f'  scale {scale:g} done at {time.perf_counter() - started:.0f} s', flush=True)
    mph = '/'.join(str(m) for m in FAST_SPEEDS_MPH)
    targets = ' '.join(f'{delay_target_ms(m):.0f}' for m in FAST_SPEEDS_MPH)
    print(f'\n== low-friction decision frontier (SIMULATED): {args.worlds} held-out worlds, '
          f'{args.seeds} seed(s), {args.dry_minutes:g} min dry per world and speed; target: 0 '
          f'false lows per hour, p95 delays <= L/V - 0.1 s ({targets} ms at {mph} mph) ==')
    print(table(['scale', 'weighted_threshold', 'false lows/h, class A', 'class B',
                 'class C', f'p95 into low, packed snow, {mph} mph [ms]',
                 f'p95 out of low, packed snow, {mph} mph [ms]',
                 'delay rows met (all transitions, 10-50 mph)'], rows))


def block_means(x: np.ndarray, n: int) -> np.ndarray:
    k = len(x) // n
    return x[:k * n].reshape(k, n).mean(axis=1)


def gain_from_statistics(mean: np.ndarray, term: np.ndarray, valid: np.ndarray,
                         fs: float) -> float:
    """-cov / var of the block means of the Hann mean and the unit-gain variance term,
    each less its centred DETREND_S moving mean (blocks within half of it of either end
    left out), over the blocks whose samples are all valid."""
    n = round(BLOCK_S * fs)
    kernel = np.ones(round(DETREND_S / BLOCK_S))
    kernel /= kernel.size
    inner = slice(kernel.size // 2, kernel.size // 2 + len(mean) // n - kernel.size + 1)

    def detrended(x: np.ndarray) -> np.ndarray:
        blocks = block_means(x, n)
        return blocks[inner] - np.convolve(blocks, kernel, 'valid')

    good = block_means(valid.astype(np.float64), n)[inner] == 1.0
    dm, du = detrended(mean)[good], detrended(term)[good]
    return float(-np.sum(dm * du) / np.sum(du * du))


def summary(sim: SimBatch, config: PipelineConfig, fs: float) -> str:
    """False lows, mu bias and RMSE on steady segments, valid share of one run."""
    out = run_pipeline(config, sim)
    mask = steady_mask(sim, out.valid, fs)
    e = out.mu[mask] - sim.mu_true[mask] if mask.any() else np.full(1, np.nan)
    return (f'{len(rising_edges(out.low))} / {e.mean():+.3f} / {np.sqrt(np.mean(e**2)):.3f}'
            f' / {100 * out.valid.mean():.0f} %')


def without_contact_loss(sim: SimBatch) -> tuple[SimBatch, float]:
    """The run with the force NaN where the wheel has no contact and CONTACT_AFTER_M
    after; the share of samples removed."""
    x = sim.position_m
    last_loss = np.maximum.accumulate(np.where(sim.normal_force_n <= 0.0, x, -np.inf))
    removed = x - last_loss < CONTACT_AFTER_M
    force = np.where(removed, np.nan, sim.lateral_force_n)
    return replace(sim, lateral_force_n=force), float(removed.mean())


def world_runs(base: PipelineConfig, args: argparse.Namespace, minutes: float):
    """(world, its simulated long_dry_drive at --mph, its config) for the nominal world
    and the held-out worlds."""
    drive = at_speed(scenario('long_dry_drive').with_duration(60.0 * minutes), args.mph)
    for w in [NOMINAL_WORLD, *(world('held_out', i) for i in range(args.worlds))]:
        yield w, simulate(w.apply(drive), seed=w.run_seed(args.mph), params=w.params), \
            world_config(base, w)


def gamma_section(base: PipelineConfig, args: argparse.Namespace) -> None:
    fs = base.sample_rate_hz
    rows = []
    for w, sim, config in world_runs(base, args, args.minutes):
        outs = {g: run_pipeline(with_gain(config, g), sim) for g in GAINS}
        mask = steady_mask(sim, outs[1.0].valid, fs)
        bias = np.array([np.mean(outs[g].mu[mask] - sim.mu_true[mask]) for g in GAINS])
        zero_bias = (f'{np.interp(0.0, bias, GAINS):.2f}' if np.all(np.diff(bias) > 0)
                     and bias[0] < 0.0 < bias[-1] else f'> {GAINS[-1]:g}')
        term = outs[1.0].filtered - outs[0.0].filtered
        stat = gain_from_statistics(outs[0.0].filtered, term, outs[1.0].valid, fs)
        rows.append([w.name, w.roughness_class, f'{w.params.relaxation_length_m:.2f}',
                     ' '.join(f'{b:+.3f}' for b in bias), zero_bias, f'{stat:.2f}'])
    print(f'\n== fused variance gain from long-run statistics (SIMULATED): long_dry_drive at '
          f'{args.mph} mph, {args.minutes:g} min per world ==')
    print(table(['world', 'class', 'relax. m', 'mu bias at gamma 0 / 1 / 2 / 3',
                 'gamma of zero bias (needs the true mu)', 'gamma from statistics'], rows))


def contact_section(base: PipelineConfig, args: argparse.Namespace) -> None:
    fs = base.sample_rate_hz
    rows = []
    for w, sim, config in world_runs(base, args, args.minutes):
        oracle, removed = without_contact_loss(sim)
        rows.append([w.name, w.roughness_class,
                     f'{100 * np.mean(sim.normal_force_n <= 0.0):.1f}',
                     summary(sim, config, fs), f'{100 * removed:.0f}',
                     summary(oracle, config, fs)])
    print(f'\n== samples without contact removed, an oracle (SIMULATED): long_dry_drive at '
          f'{args.mph} mph, {args.minutes:g} min per world; cells: false lows / mu bias / mu '
          f'RMSE / valid share ==')
    print(table(['world', 'class', '% contact loss', 'as simulated',
                 f'% removed (+{CONTACT_AFTER_M:g} m after)', 'without them'], rows))


def preload_section(base: PipelineConfig, args: argparse.Namespace) -> None:
    fs = base.sample_rate_hz
    drive = at_speed(scenario('long_dry_drive').with_duration(60.0 * args.minutes), args.mph)
    rows = []
    for i in range(args.worlds):
        drawn = world('held_out', i)
        row = [drawn.name, drawn.roughness_class]
        for preload in (drawn.preload_n, *PRELOADS_N):
            w = replace(drawn, preload_n=preload)
            sim = simulate(w.apply(drive), seed=w.run_seed(args.mph), params=w.params)
            row.append(f'{preload:.0f} N: {100 * np.mean(sim.normal_force_n <= 0.0):.1f} % '
                       f'/ {summary(sim, world_config(base, w), fs)}')
        rows.append(row)
    print(f'\n== dashpot preload (SIMULATED): long_dry_drive at {args.mph} mph, '
          f'{args.minutes:g} min per held-out world; cells: preload: % contact loss / false '
          f'lows / mu bias / mu RMSE / valid share ==')
    print(table(['world', 'class', 'as drawn', *(f'{p:.0f} N' for p in PRELOADS_N)], rows))


RUN = {'threshold': threshold_section, 'gamma': gamma_section, 'contact': contact_section,
       'preload': preload_section}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--scales', type=float, nargs='+', default=[1.0, 2.0, 4.0, 8.0],
                        help="factors on change_detector's weighted_threshold")
    parser.add_argument('--worlds', type=int, default=9, help='held-out worlds (multiple of 3)')
    parser.add_argument('--seeds', type=int, default=2, help='seeds per world, transition, speed')
    parser.add_argument('--dry-minutes', type=float, default=20.0,
                        help='threshold: dry driving per world and speed')
    parser.add_argument('--mph', type=int, default=40, help='gamma, contact, preload: speed')
    parser.add_argument('--minutes', type=float, default=5.0,
                        help='gamma, contact, preload: minutes per world')
    parser.add_argument('--sections', default=','.join(SECTIONS),
                        help=f'comma-separated, of {", ".join(SECTIONS)}')
    parser.add_argument('--params-file', type=Path, default=DEFAULT_PARAMS,
                        help='ROS 2 parameters file (default: config/friction.yaml)')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    sections = args.sections.split(',')
    unknown = sorted(set(sections) - set(SECTIONS))
    if unknown:
        print(f'unknown section(s) {", ".join(unknown)}; choose from {", ".join(SECTIONS)}',
              file=sys.stderr)
        return 2
    base = load_pipeline_config(args.params_file)
    started = time.perf_counter()
    today = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    print(f'decision frontier (SIMULATED, held-out worlds), {today}: params {args.params_file}')
    for name in SECTIONS:
        if name in sections:
            RUN[name](base, args)
    print(f'\nbenchmark time {time.perf_counter() - started:.0f} s')
    return 0

if __name__ == '__main__':
    raise SystemExit(main())

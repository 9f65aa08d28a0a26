"""Held-out benchmark of the friction chain on drawn worlds (simulated; issue 14, 1-2).

Every target row of issue 14 is measured on draws of ``daq_driver.world_family`` the
defaults were never tuned on, with the same offline pipeline as ``friction_benchmark``
(``run_pipeline``): train draws (``train``, reserved for tuning) and held-out draws
(``held_out``) side by side, met / not met on the held-out draws. All figures come from
the simulator, none from a road.

- delay: p95 decision delay into low friction (from the midpoint of the transition zone)
  and out of it (the same road driven back to its first surface), dry -> ice (skid pad),
  dry -> packed snow, wet -> slush, at 10-50 mph; target L/V - 0.1 s (L/V at 10 mph);
- false: false low decisions per hour of long_dry_drive per speed and roughness class;
- ice: false "high" decisions on ice with steering (icy_road_steering, and a dry -> ice
  change before, at and inside a curve at 20 and 40 mph);
- rmse: mu RMSE on steady segments per roughness class;

then what the held-out failures come from: one drawn group set back to the nominal world
at a time, the steering compensation on and off on ice, the fused variance gain per world,
and the same rows on the nominal world (in-sample reference).

The pipeline is told each world's preload (``friction.normal_force_n``: the dashpot
pressure is a setting the truck's user knows); nothing else is changed. Run from the
workspace root:

    source scripts/env.sh
    nice python src/friction_sensing/bench/held_out_benchmark.py [--quick]
        [--adaptive-noise-window S]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
import datetime
from pathlib import Path
import sys
import time

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from friction_benchmark import (
    DEFAULT_PARAMS,
    LOW_FRICTION_MU,
    SPEEDS_MPH,
    TRANSITIONS,
    at_speed,
    falling_edges,
    fmt_ms,
    percentile,
    rising_edges,
    run_pipeline,
    scenario,
    status,
    steady_mask,
    table,
    transition_zone,
)

from daq_driver.scenario_model import Curve, Scenario, SurfaceSegment
from daq_driver.surfaces import SURFACE_FRICTION
from daq_driver.wheel_simulator import simulate
from daq_driver.world_family import NOMINAL_WORLD, World, world
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.pipeline_config import PipelineConfig
from snowplow_runtime.units import mph_to_mps

SPLITS = ('train', 'held_out')
CLASSES = ('A', 'B', 'C')
WHEEL_GAP_M = 6.0
"""L of the targets: distance from the friction wheel to the spreader."""
LOW_PLATEAU_M = 120.0
"""Length of the low surface before the round trip drives back to the first surface."""
BACK_PLATEAU_M = 150.0
ICE_SPEEDS_MPH = (20, 40)
CURVE_OFFSETS_M = {'change just before the curve': 30.0, 'change at the curve entry': 0.0,
                   'change inside the curve': -80.0}
"""Curve start minus the position of the dry -> ice change."""
CHANGE_AT_M = 300.0
BACK_TO = {'wet_slush': 'dry_asphalt'}
"""Way back to dry asphalt where the first surface (wet, 0.65) does not exceed mu_off_at."""
SETTLE_S = 2.0


def delay_target_ms(mph: int) -> float:
    """L/V - 0.1 s, and L/V at 10 mph (issue 14 targets)."""
    lv = WHEEL_GAP_M / mph_to_mps(mph) * 1000.0
    return lv if mph <= 10 else lv - 100.0


def world_config(config: PipelineConfig, w: World) -> PipelineConfig:
    return replace(config, friction=replace(config.friction, normal_force_n=w.preload_n))


def round_trip(sc: Scenario, back_to: str | None = None) -> tuple[Scenario, float]:
    """The route driven to its final surface, LOW_PLATEAU_M on it, and back through the
    same surfaces in reverse (mirrored blends; the last one ends on ``back_to`` if given);
    returns it with the position where the way back starts [m]."""
    segs = list(sc.surfaces)
    last = segs[-1]
    low_end = last.start_m + last.transition_m + LOW_PLATEAU_M
    segs[-1] = replace(last, length_m=low_end - last.start_m)
    start = low_end
    for k in range(len(segs) - 2, -1, -1):
        length = segs[k].length_m if k > 0 else BACK_PLATEAU_M
        blend = segs[k + 1].transition_m
        surface = back_to if k == 0 and back_to else segs[k].surface
        mu = SURFACE_FRICTION[surface] if k == 0 and back_to else segs[k].mu
        segs.append(SurfaceSegment(surface, mu, start, length, blend))
        start += length
    return replace(sc, surfaces=tuple(segs), route_length_m=start), low_end


def rising_blend_middle(sc: Scenario, after_m: float, threshold: float) -> float:
    """Midpoint [m] of the first blend after ``after_m`` in which the true mu rises
    through ``threshold``."""
    for prev, seg in zip(sc.surfaces, sc.surfaces[1:], strict=False):
        if seg.start_m >= after_m and prev.mu < threshold <= seg.mu:
            return seg.start_m + 0.5 * seg.transition_m
    raise ValueError(f'{sc.name}: no blend rises through mu = {threshold}')


def ice_at_curve(offset_m: float) -> Scenario:
    """icy_road_steering's road, dry until CHANGE_AT_M (10 m blend to ice), a curve of
    radius 150 m starting ``offset_m`` after the change, repeating every 500 m."""
    base = scenario('icy_road_steering')
    surfaces = (SurfaceSegment('dry_asphalt', SURFACE_FRICTION['dry_asphalt'], 0.0,
                               CHANGE_AT_M, 0.0),
                SurfaceSegment('ice', SURFACE_FRICTION['ice'], CHANGE_AT_M, None, 10.0))
    curve = Curve(CHANGE_AT_M + offset_m, 150.0, 120.0, 40.0, 500.0, None)
    return replace(base, surfaces=surfaces, curves=(curve,), lane_changes=(),
                   duration_s=None, route_length_m=CHANGE_AT_M + 1200.0)


@dataclass
class SplitResult:
    worlds: list[World]
    delay_in: dict[tuple[str, int], list[float]] = field(default_factory=dict)
    delay_out: dict[tuple[str, int], list[float]] = field(default_factory=dict)
    pre_low: dict[tuple[str, int], int] = field(default_factory=dict)
    """Runs already low on entering the zone (a false low on the first surface)."""
    dry: dict[tuple[str, int], list[int]] = field(default_factory=dict)
    """(class, mph) -> [false lows, of them in the first 5 s, seconds driven]."""
    per_world: dict[str, dict] = field(default_factory=dict)
    ice: dict[str, list[float]] = field(default_factory=dict)
    """case -> [false highs, runs, ice samples low, ice samples]."""
    errors: dict[str, list[np.ndarray]] = field(default_factory=dict)


def _world_row(result: SplitResult, w: World) -> dict:
    return result.per_world.setdefault(w.name, {
        'class': w.roughness_class, 'gd': w.roughness_gd_m3, 'preload': w.preload_n,
        'noise': w.params.force_noise_std_n, 'relax': w.params.relaxation_length_m,
        'inertia': w.params.lateral_inertia_mass_kg, 'contact': {}, 'false': 0, 'hours': 0.0,
        'spread': [], 'bias': []})


def _keep_errors(result: SplitResult, w: World, sim, out, fs: float) -> None:
    mask = steady_mask(sim, out.valid, fs)
    result.errors.setdefault(w.roughness_class, []).append(out.mu[mask] - sim.mu_true[mask])


def run_delays(result: SplitResult, config: PipelineConfig, seeds: int) -> None:
    fs = config.sample_rate_hz
    for key, name in TRANSITIONS.items():
        base, back_start = round_trip(scenario(name), BACK_TO.get(key))
        start_m, end_m = transition_zone(scenario(name), LOW_FRICTION_MU)
        middle_in = 0.5 * (start_m + end_m)
        middle_out = rising_blend_middle(base, back_start, config.detector.mu_off_at)
        for mph in SPEEDS_MPH:
            into, out_of = [], []
            pre = 0
            for w in result.worlds:
                for seed in range(seeds):
                    sim = simulate(w.apply(at_speed(base, mph)), seed=w.run_seed(100 + seed),
                                   params=w.params)
                    out = run_pipeline(world_config(config, w), sim)
                    x = sim.position_m
                    k_start, k_back = (int(np.searchsorted(x, m)) for m in (start_m, back_start))
                    k_in, k_out = (int(np.searchsorted(x, m)) for m in (middle_in, middle_out))
                    pre += int(out.low[k_start])
                    lows = k_start + np.flatnonzero(out.low[k_start:k_back])
                    into.append((lows[0] - k_in) / fs * 1e3 if lows.size else np.inf)
                    highs = k_back + np.flatnonzero(out.low[k_back:] == 0)
                    decided = lows.size and highs.size
                    out_of.append((highs[0] - k_out) / fs * 1e3 if decided else np.inf)
                    _keep_errors(result, w, sim, out, fs)
            result.delay_in[(key, mph)] = into
            result.delay_out[(key, mph)] = out_of
            result.pre_low[(key, mph)] = pre


def run_dry(result: SplitResult, config: PipelineConfig, seconds: float) -> None:
    fs = config.sample_rate_hz
    base = scenario('long_dry_drive').with_duration(seconds)
    first = round(5.0 * fs)
    for mph in SPEEDS_MPH:
        for w in result.worlds:
            sim = simulate(w.apply(at_speed(base, mph)), seed=w.run_seed(mph),
                           params=w.params)
            cfg = world_config(config, w)
            out = run_pipeline(cfg, sim)
            edges = rising_edges(out.low)
            cell = result.dry.setdefault((w.roughness_class, mph), [0, 0, 0.0])
            cell[0] += len(edges)
            cell[1] += int(np.sum(edges < first))
            cell[2] += seconds
            row = _world_row(result, w)
            row['contact'][mph] = float(np.mean(sim.normal_force_n <= 0.0))
            row['false'] += len(edges)
            row['hours'] += seconds / 3600.0
            mask = steady_mask(sim, out.valid, fs)
            if mask.any():
                spread = np.std(out.filtered[mask] / w.preload_n - sim.mu_true[mask])
                weight = cfg.detector.mu_sigma_gain * np.median(out.mu_sigma[mask])
                row['spread'].append(spread / weight)
                row['bias'].append(float(np.mean(out.mu[mask] - sim.mu_true[mask])))
            _keep_errors(result, w, sim, out, fs)


def run_ice(result: SplitResult, config: PipelineConfig, seeds: int) -> None:
    fs = config.sample_rate_hz
    cases: list[tuple[str, Scenario, float]] = [
        ('icy_road_steering (25 mph)', scenario('icy_road_steering'), 0.0)]
    for label, offset in CURVE_OFFSETS_M.items():
        for mph in ICE_SPEEDS_MPH:
            cases.append((f'{label}, {mph} mph', at_speed(ice_at_curve(offset), mph),
                          CHANGE_AT_M + 10.0))
    for label, base, ice_from_m in cases:
        cell = result.ice.setdefault(label, [0, 0, 0, 0])
        for w in result.worlds:
            for seed in range(seeds):
                sim = simulate(w.apply(base), seed=w.run_seed(200 + seed), params=w.params)
                out = run_pipeline(world_config(config, w), sim)
                k_ice = int(np.searchsorted(sim.position_m, ice_from_m))
                on_ice = out.low[k_ice:]
                cell[0] += len(falling_edges(on_ice))
                cell[1] += 1
                settled = on_ice[round(SETTLE_S * fs):]
                cell[2] += int(settled.sum())
                cell[3] += settled.size
                _keep_errors(result, w, sim, out, fs)


def nominal_parts(w: World) -> dict[str, World]:
    """The world as drawn, and with one group of drawn quantities set back to today's
    simulator (NOMINAL_WORLD) at a time, then all of them (the preload stays drawn)."""
    p, n = w.params, NOMINAL_WORLD.params
    groups = {
        'relaxation length 0.1 m': ('relaxation_length_m',),
        'load-cell noise 15 N': ('force_noise_std_n',),
        'no arm inertial load': ('lateral_inertia_mass_kg',),
        'linear slip curve, nominal cornering stiffness': ('slip_saturation',
                                                           'slip_sensitivity'),
        'nominal accelerometer (noise, no bias, cross-axis)': (
            'accel_noise_std_mps2', 'lateral_accel_bias_mps2', 'vertical_accel_bias_mps2',
            'accel_cross_axis'),
        'nominal suspension (mass, spring, damping)': ('wheel_mass_kg',
                                                       'tyre_stiffness_n_per_m',
                                                       'damping_ratio'),
    }
    road = replace(w, roughness_gd_m3=NOMINAL_WORLD.roughness_gd_m3, bumps=(),
                   params=replace(p, rough_patch_every_m=0.0))
    out = {'as drawn': w,
           'class B road, no class D patches, no potholes/joints/heaves': road}
    for label, names in groups.items():
        out[label] = replace(w, params=replace(p, **{k: getattr(n, k) for k in names}))
    out['all of the above (the preload stays drawn)'] = replace(
        NOMINAL_WORLD, name=w.name, seed=w.seed, roughness_class=w.roughness_class,
        preload_n=w.preload_n)
    return out


def causes_section(config: PipelineConfig, worlds: Sequence[World], mph: int,
                   seconds: float) -> None:
    """False lows and mu bias on long_dry_drive at ``mph`` with one drawn group at a time
    set back to the nominal world (what the failures come from, measured)."""
    fs = config.sample_rate_hz
    base = at_speed(scenario('long_dry_drive').with_duration(seconds), mph)
    rows: dict[str, list] = {}
    for w in worlds:
        for label, variant in nominal_parts(w).items():
            sim = simulate(variant.apply(base), seed=w.run_seed(mph), params=variant.params)
            cfg = world_config(config, variant)
            out = run_pipeline(cfg, sim)
            mask = steady_mask(sim, out.valid, fs)
            cell = rows.setdefault(label, [0, 0.0, [], [], []])
            cell[0] += len(rising_edges(out.low))
            cell[1] += seconds / 3600.0
            cell[2].append(float(np.mean(sim.normal_force_n <= 0.0)))
            cell[3].append(out.mu[mask] - sim.mu_true[mask])
            cell[4].append(float(np.std(out.filtered[mask] / variant.preload_n
                                        - sim.mu_true[mask])
                                 / (cfg.detector.mu_sigma_gain
                                    * np.median(out.mu_sigma[mask]))))
    print(f'\n== what the held-out failures come from (SIMULATED): long_dry_drive at {mph} mph, '
          f'{len(worlds)} held-out worlds x {seconds / 60:g} min, one drawn group set back '
          'to today\'s simulator at a time ==')
    table_rows = []
    for label, (count, hours, contact, errors, spread) in rows.items():
        e = np.concatenate(errors)
        table_rows.append([label, count, f'{count / hours:.0f}', f'{100 * np.mean(contact):.1f}',
                           f'{e.mean():+.3f}', f'{np.sqrt(np.mean(e**2)):.3f}',
                           f'{np.median(spread):.2f}'])
    print(table(['held-out worlds with', 'false lows', 'per hour', '% contact loss',
                 'mu bias', 'mu RMSE', 'spread/s'], table_rows))


def nominal_section(config: PipelineConfig, seeds: int, seconds: float) -> None:
    """The same rows on the nominal world (today's simulator, in-sample): the reference
    that ties this harness to friction_benchmark's figures."""
    result = SplitResult([NOMINAL_WORLD])
    run_delays(result, config, seeds)
    run_dry(result, config, seconds)
    rows = []
    for (key, mph), into in result.delay_in.items():
        count = result.dry[('B', mph)][0]
        rows.append([key, mph, f'{delay_target_ms(mph):.0f}', fmt_ms(percentile(into, 95)),
                     f'{result.pre_low[(key, mph)]}/{len(into)}',
                     fmt_ms(percentile(result.delay_out[(key, mph)], 95)), count])
    print(f'\n== nominal world (today\'s simulator, IN-SAMPLE, SIMULATED): {seeds} seeds per '
          f'cell, {seconds / 60:g} min of long_dry_drive per speed; mu RMSE on steady '
          f'segments {rmse(result.errors["B"])[0]:.3f} ==')
    print(table(['transition', 'mph', 'target ms', 'p95 into', 'pre', 'p95 out of',
                 'dry false lows at this speed'], rows))


GAMMAS = (1.0, 1.5, 2.0, 3.0)


def with_gain(config: PipelineConfig, gain: float) -> PipelineConfig:
    """The configuration with the fused filter's variance gain gamma set to `gain`."""
    f = config.filter
    return replace(config, filter=replace(f, fused=replace(f.fused, variance_gain=gain)))


def gamma_section(config: PipelineConfig, worlds: Sequence[World], mph: int,
                  seconds: float) -> None:
    """mu bias, RMSE and false lows on long_dry_drive per held-out world with the fused
    filter's variance gain gamma set per world (what a per-truck calibration could reach)."""
    fs = config.sample_rate_hz
    base = at_speed(scenario('long_dry_drive').with_duration(seconds), mph)
    rows = []
    for w in worlds:
        sim = simulate(w.apply(base), seed=w.run_seed(mph), params=w.params)
        row = [w.name, f'{w.params.relaxation_length_m:.2f}']
        for gamma in GAMMAS:
            cfg = with_gain(world_config(config, w), gamma)
            out = run_pipeline(cfg, sim)
            mask = steady_mask(sim, out.valid, fs)
            e = out.mu[mask] - sim.mu_true[mask]
            row.append(f'{e.mean():+.3f} {np.sqrt(np.mean(e**2)):.3f} '
                       f'{len(rising_edges(out.low))}')
        rows.append(row)
    print(f'\n== fused variance gain gamma per world (SIMULATED): long_dry_drive at {mph} mph, '
          f'{seconds / 60:g} min per held-out world; cells: mu bias, mu RMSE, false lows ==')
    print(table(['world', 'relax. m', *(f'gamma {g:g}' for g in GAMMAS)], rows))


def ice_causes_section(config: PipelineConfig, worlds: Sequence[World], seeds: int) -> None:
    """False highs on ice with the steering compensation as configured and switched off."""
    off = replace(config, steering=replace(config.steering, enabled=False))
    print('\n== false highs on ice with steering (SIMULATED): held-out worlds, steering '
          'compensation on (default) and off ==')
    on_off = []
    for cfg in (config, off):
        result = SplitResult(list(worlds))
        run_ice(result, cfg, seeds)
        on_off.append(result.ice)
    rows = [[case, *(f'{ice[case][0]} in {ice[case][1]} runs' for ice in on_off)]
            for case in on_off[0]]
    print(table(['case', 'false highs, default', 'compensation off'], rows))


def run_split(split: str, config: PipelineConfig, n_worlds: int, seeds: int,
              dry_s: float) -> SplitResult:
    result = SplitResult([world(split, i) for i in range(n_worlds)])
    run_delays(result, config, seeds)
    run_dry(result, config, dry_s)
    run_ice(result, config, seeds)
    return result


def rmse(errors: Sequence[np.ndarray]) -> tuple[float, float, int]:
    e = np.concatenate(errors) if errors else np.empty(0)
    if e.size == 0:
        return float('nan'), float('nan'), 0
    return float(np.sqrt(np.mean(e**2))), float(e.mean()), int(e.size)


def print_worlds(split: str, result: SplitResult) -> None:
    print(f'\n== worlds of {split} (simulated): drawn quantities and what they gave ==')
    rows = []
    for name, r in result.per_world.items():
        contact = r['contact']
        spread = np.median(r['spread']) if r['spread'] else float('nan')
        rows.append([name, r['class'], f'{r["gd"] * 1e6:.0f}', f'{r["preload"]:.0f}',
                     f'{r["noise"]:.0f}', f'{r["relax"]:.2f}', f'{r["inertia"]:.0f}',
                     ' '.join(f'{100 * contact[m]:.1f}' for m in SPEEDS_MPH),
                     f'{r["false"] / r["hours"]:.0f}', f'{spread:.2f}',
                     f'{np.mean(r["bias"]) if r["bias"] else float("nan"):+.3f}'])
    print('G_d: ISO 8608 G_d(n0) [1e-6 m^3]; contact loss: share of samples with zero '
          'normal force on long_dry_drive at 10/20/30/40/50 mph;')
    print('spread/s: std of the filtered mu about the true mu on steady dry road over the '
          'detector\'s noise weight mu_sigma_gain x mu_sigma (1 = as the detector assumes);')
    print('mu bias: mean published mu minus true mu on the same steady dry road.')
    print(table(['world', 'class', 'G_d', 'preload N', 'load-cell noise N', 'relax. m',
                 'm_arm kg',
                 '% contact loss by speed', 'false/h', 'spread/s', 'mu bias'], rows))


def target_rows(results: dict[str, SplitResult]) -> list[list[str]]:
    train, held = results['train'], results['held_out']
    rows = []
    for which, label in (('delay_in', 'into'), ('delay_out', 'out of')):
        for key in TRANSITIONS:
            for mph in SPEEDS_MPH:
                target = delay_target_ms(mph)
                t95, h95 = (percentile(getattr(r, which)[(key, mph)], 95) for r in (train, held))
                cells = [fmt_ms(t95), fmt_ms(h95)]
                ok = [t95 <= target, h95 <= target]
                if which == 'delay_in':
                    ok = [o and r.pre_low[(key, mph)] == 0
                          for o, r in zip(ok, (train, held), strict=True)]
                    cells = [f'{c} (pre {r.pre_low[(key, mph)]}/{len(r.delay_in[(key, mph)])})'
                             for c, r in zip(cells, (train, held), strict=True)]
                rows.append([f'p95 delay {label} low, {key}, {mph} mph', f'<= {target:.0f} ms',
                             *cells, *(status(o) for o in ok)])
    for klass in CLASSES:
        for mph in SPEEDS_MPH:
            cells = []
            for r in (train, held):
                count, early, seconds = r.dry.get((klass, mph), (0, 0, 0.0))
                cells.append((count, early, seconds))
            rows.append([f'false lows, dry, class {klass}, {mph} mph', '0 per h',
                         *(f'{c} in {s / 3600:.2f} h ({e} in first 5 s)'
                           for c, e, s in cells),
                         *(status(c == 0) for c, _, _ in cells)])
    for label in held.ice:
        t, h = train.ice[label], held.ice[label]
        rows.append([f'false highs on ice, {label}', '0',
                     f'{t[0]} in {t[1]} runs ({100 * t[2] / max(t[3], 1):.0f} % low)',
                     f'{h[0]} in {h[1]} runs ({100 * h[2] / max(h[3], 1):.0f} % low)',
                     status(t[0] == 0), status(h[0] == 0)])
    for klass in CLASSES:
        (t_rmse, t_bias, _), (h_rmse, h_bias, _) = (
            rmse(r.errors.get(klass, [])) for r in (train, held))
        rows.append([f'mu RMSE on steady segments, class {klass}', '<= 0.030',
                     f'{t_rmse:.3f} (bias {t_bias:+.3f})', f'{h_rmse:.3f} (bias {h_bias:+.3f})',
                     status(t_rmse <= 0.03), status(h_rmse <= 0.03)])
    return rows


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='3 worlds per split, 1 seed, 5 min dry per world and speed')
    parser.add_argument('--worlds', type=int, help='worlds per split (a multiple of 3)')
    parser.add_argument('--seeds', type=int, help='seeds per world, transition and speed')
    parser.add_argument('--dry-minutes', type=float, help='dry driving per world and speed')
    parser.add_argument('--params-file', type=Path, default=DEFAULT_PARAMS,
                        help='ROS 2 parameters file (default: config/friction.yaml)')
    parser.add_argument('--adaptive-noise-window', type=float, metavar='S',
                        help="set change_detector's adaptive_noise_window_s (0 = off)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    config = load_pipeline_config(args.params_file)
    if args.adaptive_noise_window is not None:
        config = replace(config, detector=replace(
            config.detector, adaptive_noise_window_s=args.adaptive_noise_window))
    n_worlds = args.worlds or (3 if args.quick else 9)
    seeds = args.seeds or (1 if args.quick else 2)
    dry_s = 60.0 * (args.dry_minutes or (5.0 if args.quick else 20.0))
    started = time.perf_counter()
    today = datetime.datetime.now(datetime.UTC).strftime('%Y-%m-%d %H:%M UTC')
    print(f'held-out worlds benchmark (SIMULATED), {today}: params {args.params_file}, '
          f'{n_worlds} worlds per split (classes A, B, C in turn), {seeds} seed(s) per '
          f'world and cell, {dry_s / 60:.0f} min dry per world and speed, '
          f'adaptive_noise_window_s {config.detector.adaptive_noise_window_s:g}')
    results = {split: run_split(split, config, n_worlds, seeds, dry_s) for split in SPLITS}
    for split, result in results.items():
        print_worlds(split, result)
    causes_section(config, results['held_out'].worlds, 40, 60.0 * (2.0 if args.quick else 5.0))
    ice_causes_section(config, results['held_out'].worlds, seeds)
    gamma_section(config, results['held_out'].worlds, 40, 60.0 * (3.0 if args.quick else 5.0))
    nominal_section(config, 2 if args.quick else 4, 60.0 * (5.0 if args.quick else 10.0))
    print('\n== Targets of issue 14 (SIMULATED; train = in-sample draws reserved for tuning, '
          'held-out = never used for tuning) ==')
    print('delay into low: from the midpoint of the transition zone (friction_benchmark), '
          '"pre" = runs already low on entering it (a false low: not met);')
    print('delay out of low: from the midpoint of the blend of the way back in which the true '
          'mu rises through mu_off_at (skid pad: mix 0.40 -> dry, packed snow -> dry,')
    print('slush -> dry asphalt, since wet 0.65 does not exceed mu_off_at); "miss" = no '
          'decision; p95 over worlds x seeds.')
    print(table(['target row', 'target', 'train', 'held-out', 'train status',
                 'held-out status'], target_rows(results)))
    print(f'\nbenchmark time {time.perf_counter() - started:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

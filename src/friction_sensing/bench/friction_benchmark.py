"""Benchmark of the friction pipeline on the daq_driver simulator's scenarios.

Measures (report sections in brackets):

1. ``snr``: signal-to-noise of every force filter on a dry -> ice step (Table 1.2,
   eq. 1.11), on ``dry_ice_dry`` at 10-50 mph and several seeds;
2. ``step``: delay of every filter to 50 % and 90 % of an artificial perfect step added to
   a dry-asphalt force signal (Fig. 1.9), with a plot like Fig. 1.9;
3. ``delay``: decision delay of the full pipeline on the threshold-crossing transitions
   (skid pad dry -> wet/soft-ice mix -> ice, dry -> packed snow, wet -> slush) at 10-50
   mph: from the sample where the wheel reaches the midpoint of the transition zone to
   the sample where low_friction turns 1. The zone is the whole transition from the last
   surface at or above ``LOW_FRICTION_MU`` to the route's final surface (the skid pad's
   dry -> ice transition runs through the wet asphalt / soft ice mix, section 2.3.2);
   the delay from the midpoint of the single blend in which the true mu crosses
   ``LOW_FRICTION_MU`` (the stricter reading) is printed too;
4. ``false``: false low-friction decisions per hour of dry driving (long_dry_drive: rough
   patches, bumps, lane changes, curves, slow-downs) at 10-50 mph, and spurious
   toggling on ice with steering (icy_road_steering);
5. ``rmse``: mu RMSE on steady segments (see ``steady_mask``);
6. ``throughput``: samples/s of the pipeline (and of each stage) and of the ``offline``
   command end to end, on one core;
7. ``compare``: delay / false-alarm / RMSE of alternative filters and detectors (the
   report's methods and the options added here), to justify the defaults;
8. ``causes``: false low-friction decisions at 20 mph with one cause at a time taken out
   of the simulated drive, or handed to the compensation (what limits them).

Run from the workspace root (see README.md):

    source scripts/env.sh
    PYTHONPATH=$PWD/src/friction_sensing:$PWD/src/daq_driver:$PYTHONPATH \\
        python src/friction_sensing/bench/friction_benchmark.py [--quick] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
import os
from pathlib import Path
import sys
import tempfile
import time

import numpy as np

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
WORKSPACE_ROOT = PACKAGE_ROOT.parents[1]
for _path in (PACKAGE_ROOT, WORKSPACE_ROOT / 'src' / 'daq_driver'):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from daq_driver.scenario import (  # noqa: E402
    Scenario,
    SpeedProfile,
    load_scenario,
    resolve_scenario,
)
from daq_driver.scenario_model import TruckResponse  # noqa: E402
from daq_driver.surfaces import SURFACE_FRICTION  # noqa: E402
from daq_driver.wheel_simulator import SimBatch, WheelParameters, simulate  # noqa: E402
from friction_sensing.change_detector import ChangeDetector  # noqa: E402
from friction_sensing.config_loader import load_pipeline_config  # noqa: E402
from friction_sensing.offline import main as offline_main  # noqa: E402
from friction_sensing.pipeline import (  # noqa: E402
    DetectionStage,
    EstimationStage,
    FrictionPipeline,
    SteeringStage,
    build_force_filter,
    filter_delay_samples,
)
from friction_sensing.pipeline_config import FilterConfig, PipelineConfig  # noqa: E402
from snowplow_runtime.units import mph_to_mps  # noqa: E402

DEFAULT_PARAMS = PACKAGE_ROOT / 'config' / 'friction.yaml'
SPEEDS_MPH = (10, 20, 30, 40, 50)
TARGET_SPEEDS_MPH = (20, 30, 40, 50)
TRANSITIONS = {
    'skid_pad': 'skid_pad_30mph',
    'packed_snow': 'dry_to_packed_snow',
    'wet_slush': 'wet_to_slush',
}
TARGET_TRANSITIONS = ('skid_pad', 'packed_snow')
LOW_FRICTION_MU = 0.6
"""Physical low-friction level: the transition zones are where the true mu crosses it."""
BATCH = 4096
SETTLE_S = 2.0
"""Steady segments exclude this long after any change of the true mu (see steady_mask)."""
START_S = 5.0
"""... and the first seconds of a run (filter and detector start-up)."""
TARGETS = {
    'delay_p95_ms': 150.0,
    'false_per_hour': 0.0,
    'rmse': 0.03,
    'offline_samples_per_s': 80_000.0,
}


# --------------------------------------------------------------------------- helpers


def scenario(name: str) -> Scenario:
    return load_scenario(resolve_scenario(name))


def at_speed(sc: Scenario, mph: float) -> Scenario:
    """The scenario with its base speed profile replaced by a constant speed."""
    return replace(sc, speed=SpeedProfile((0.0,), (mph_to_mps(mph),)))


def run_pipeline(config: PipelineConfig, sim: SimBatch, batch: int = BATCH):
    """Run FrictionPipeline over a simulated run in batches; concatenated arrays (the
    simulated yaw rate and steering wheel angle are used with ``steering.curvature_source:
    yaw_rate`` and ``steering_angle`` only)."""
    pipeline = FrictionPipeline(config)
    parts = []
    for start in range(0, len(sim), batch):
        s = slice(start, start + batch)
        parts.append(
            pipeline.process(
                sim.lateral_force_n[s],
                sim.lateral_accel_mps2[s],
                sim.vertical_accel_mps2[s],
                sim.speed_mps[s],
                yaw_rate_radps=sim.yaw_rate_radps[s],
                steering_angle_rad=sim.steering_wheel_angle_rad[s],
            )
        )
    return _Joined(
        mu=np.concatenate([p.mu for p in parts]),
        low=np.concatenate([p.low_friction for p in parts]),
        valid=np.concatenate([p.valid for p in parts]),
        filtered=np.concatenate([p.filtered_force_n for p in parts]),
        mu_sigma=np.concatenate([p.mu_sigma for p in parts]),
        events=[e for p in parts for e in p.events],
    )


@dataclass
class _Joined:
    mu: np.ndarray
    low: np.ndarray
    valid: np.ndarray
    filtered: np.ndarray
    mu_sigma: np.ndarray
    events: list = field(default_factory=list)


def rising_edges(low: np.ndarray) -> np.ndarray:
    """Sample indices where low_friction turns 0 -> 1 (a low at sample 0 counts)."""
    low = low.astype(np.int8)
    return np.flatnonzero(np.diff(np.r_[0, low]) == 1)


def falling_edges(low: np.ndarray) -> np.ndarray:
    low = low.astype(np.int8)
    return np.flatnonzero(np.diff(np.r_[0, low]) == -1)


def crossing_zone(sc: Scenario, threshold: float) -> tuple[float, float]:
    """(start, end) [m] of the surface blend in which the true mu falls below
    ``threshold`` (first such blend)."""
    for prev, seg in zip(sc.surfaces, sc.surfaces[1:], strict=False):
        if prev.mu >= threshold > seg.mu:
            return seg.start_m, seg.start_m + seg.transition_m
    raise ValueError(f'{sc.name}: no transition crosses mu = {threshold}')


def transition_zone(sc: Scenario, threshold: float) -> tuple[float, float]:
    """(start, end) [m] of the whole transition from the last surface at or above
    ``threshold`` to the route's final surface (skid pad: dry asphalt -> wet asphalt /
    soft ice mix -> ice, section 2.3.2)."""
    start, _ = crossing_zone(sc, threshold)
    last = sc.surfaces[-1]
    return start, last.start_m + last.transition_m


def percentile(values: Sequence[float], q: float) -> float:
    array = np.asarray(values, dtype=float)
    if array.size == 0:
        return float('nan')
    if np.isinf(array).any():
        return float(np.percentile(np.where(np.isinf(array), 1e12, array), q))
    return float(np.percentile(array, q))


def fmt_ms(value: float) -> str:
    if not np.isfinite(value) or value > 1e9:
        return 'miss'
    return f'{value:.0f}'


def table(headers: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    rows = [[str(c) for c in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]
    line = '  '.join(h.rjust(w) for h, w in zip(headers, widths, strict=True))
    rule = '  '.join('-' * w for w in widths)
    body = ['  '.join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return '\n'.join([line, rule, *body])


def status(ok: bool) -> str:
    return 'MET' if ok else 'NOT MET'


def steady_mask(sim: SimBatch, valid: np.ndarray, fs: float) -> np.ndarray:
    """Samples on steady surface: valid, at least START_S into the run and at least
    SETTLE_S after the last change of the true mu (so the transition zones themselves
    and the filters' and detectors' settling after them are excluded)."""
    n = len(sim)
    changed = np.r_[True, np.abs(np.diff(sim.mu_true)) > 1e-9]
    index = np.arange(n)
    last_change = np.maximum.accumulate(np.where(changed, index, 0))
    settle = round(SETTLE_S * fs)
    return valid & (index >= round(START_S * fs)) & (index - last_change >= settle)


# --------------------------------------------------------------------------- 1. SNR

SNR_FILTERS: dict[str, Callable[[FilterConfig], FilterConfig]] = {
    'butterworth 1 Hz': lambda f: replace(f, filter_type='butterworth'),
    'hann_mean': lambda f: replace(f, filter_type='hann_mean'),
    'biased_qmf (adaptive K)': lambda f: replace(f, filter_type='biased_qmf'),
    'biased_qmf (K = 0)': lambda f: replace(
        f, filter_type='biased_qmf', biased_qmf=replace(f.biased_qmf, adapt_bias=False)
    ),
    'accel_aided': lambda f: replace(f, filter_type='accel_aided'),
    'fused': lambda f: replace(f, filter_type='fused'),
}


def filter_output(filter_config: FilterConfig, sim: SimBatch, fs: float) -> np.ndarray:
    """A force filter alone (no steering compensation: the runs used have none)."""
    run = build_force_filter(filter_config, fs)
    ones = np.ones(len(sim), bool)
    return run(sim.lateral_force_n, ones, sim.vertical_accel_mps2, ones, sim.speed_mps)


def snr_section(config: PipelineConfig, seeds: int, out_dir: Path, plots: bool) -> dict:
    """Table 1.2 on dry_ice_dry: 4 s of dry before the ice and 4 s of ice after the
    filters settled (0.75 s after the end of the 2 m transition), like Fig. 1.3."""
    fs = config.sample_rate_hz
    base = scenario('dry_ice_dry_30mph')
    ice = base.surfaces[1]
    results: dict[str, dict[int, list[tuple[float, float, float, float]]]] = {
        k: {m: [] for m in SPEEDS_MPH} for k in SNR_FILTERS
    }
    example = None
    for mph in SPEEDS_MPH:
        for seed in range(seeds):
            sim = simulate(at_speed(base, mph), seed=7000 + 97 * seed + mph)
            x = sim.position_m
            k_ice = int(np.searchsorted(x, ice.start_m + ice.transition_m))
            k_dry = int(np.searchsorted(x, ice.start_m))
            four = round(4.0 * fs)
            settle = round(0.75 * fs)
            dry = slice(k_dry - four, k_dry)
            icy = slice(k_ice + settle, min(k_ice + settle + four, len(sim)))
            for name, make in SNR_FILTERS.items():
                y = filter_output(make(config.filter), sim, fs)
                results[name][mph].append(
                    (y[dry].mean(), y[dry].std(), y[icy].mean(), y[icy].std())
                )
            if mph == 30 and seed == 0:
                example = (sim, k_dry)
    rows = []
    summary = {}
    for name in SNR_FILTERS:
        ratios = {}
        printed = {}
        for mph in SPEEDS_MPH:
            stats = np.array(results[name][mph])
            step = stats[:, 0] - stats[:, 2]
            noise = stats[:, 1] + stats[:, 3]
            ratios[mph] = float(np.median(step / noise))
            printed[mph] = float(np.median(noise / step * 100.0))
        overall = float(np.median(list(ratios.values())))
        summary[name] = overall
        rows.append(
            [name, *(f'{ratios[m]:.2f}' for m in SPEEDS_MPH), f'{overall:.2f}',
             f'{printed[30]:.0f}']
        )
    print('\n== 1. Table 1.2: signal-to-noise of the filters (dry -> ice, 4 s each) ==')
    print('SN = (mu_high - mu_low) / (sigma_high + sigma_low), higher is better. Eq. 1.11')
    print('is printed as (sigma_high + sigma_low) / (mu_high - mu_low) x 100 (noise over')
    print('step), but Table 1.2 ranks Butterworth 1.9 < QMF 4.0 < accel-aided 7.8 as')
    print('"better", which only step over noise does; we use step over noise and also give')
    print('the printed form (last column, 30 mph, lower is better).')
    print(f'median over {seeds} seed(s) per speed:')
    print(table(['filter', *(f'{m} mph' for m in SPEEDS_MPH), 'median', 'eq1.11@30'], rows))
    if plots and example is not None:
        _plot_filters(config, *example, out_dir / 'fig_1_3_filters_dry_ice.png')
    return summary


def _plot_filters(config: PipelineConfig, sim: SimBatch, k_dry: int, path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fs = config.sample_rate_hz
    s = slice(k_dry - round(4 * fs), k_dry + round(4 * fs))
    t = (np.arange(len(sim))[s] - k_dry) / fs
    figure, axis = plt.subplots(figsize=(10, 5))
    axis.plot(t, sim.lateral_force_n[s], color='0.75', lw=0.4, label='raw force')
    for name, make in SNR_FILTERS.items():
        axis.plot(t, filter_output(make(config.filter), sim, fs)[s], lw=1.2, label=name)
    axis.plot(t, sim.mu_true[s] * 1500.0, 'k--', lw=0.8, label='mu_true x F_N')
    axis.set_xlabel('time from the dry -> ice transition [s]')
    axis.set_ylabel('lateral force [N]')
    axis.set_title('Dry asphalt -> ice at 30 mph (like Fig. 1.3 / Table 1.2)')
    axis.legend(loc='upper right', fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    print(f'plot: {path}')


# --------------------------------------------------------------------------- 2. step delay


def step_section(config: PipelineConfig, steps: int, out_dir: Path, plots: bool) -> dict:
    """Fig. 1.9: an artificial perfect step on a dry-asphalt force signal.

    The step takes the mean dry force down to the ice level (mu 0.85 -> 0.15), in two
    forms: *added* (a constant offset, as in the report) and *scaled* (the force times
    0.15 / 0.85 from the step on: by eq. 1.1 the road noise scales with mu too, which is
    what a real surface change does and what the variance-based filters rely on). Each
    filter runs on the signal with and without the step; the difference is its step
    response in the presence of the same road noise. Delay = first time the difference
    passes 50 % / 90 % of the ideal step. Median (and p90) over ``steps`` step times.
    """
    fs = config.sample_rate_hz
    base = replace(
        scenario('long_dry_drive'), lane_changes=(), curves=(), speed_changes=(), bumps=()
    )
    sim = simulate(at_speed(base.with_duration(12.0 * steps + 20.0), 30), seed=4242)
    force = sim.lateral_force_n
    ratio = 0.15 / 0.85
    size = -force.mean() * (1.0 - ratio)
    after = round(3.0 * fs)
    outputs = {}
    delays = {name: {kind: ([], []) for kind in ('added', 'scaled')} for name in SNR_FILTERS}
    for name, make in SNR_FILTERS.items():
        reference = filter_output(make(config.filter), sim, fs)
        for j in range(steps):
            k0 = round((15.0 + 12.0 * j) * fs)
            for kind in ('added', 'scaled'):
                stepped = force.copy()
                if kind == 'added':
                    stepped[k0:] += size
                else:
                    stepped[k0:] *= ratio
                y = filter_output(
                    make(config.filter), replace(sim, lateral_force_n=stepped), fs
                )
                d = (y - reference)[k0 : k0 + after] / size
                for target, store in zip((0.5, 0.9), delays[name][kind], strict=True):
                    hit = np.flatnonzero(d >= target)
                    store.append(hit[0] / fs * 1000.0 if hit.size else np.inf)
                if j == 0:
                    outputs[(name, kind)] = y
    rows = []
    summary = {}
    for name, kinds in delays.items():
        row = [name]
        for kind in ('added', 'scaled'):
            d50, d90 = kinds[kind]
            row += [fmt_ms(np.median(d50)), fmt_ms(np.median(d90)), fmt_ms(percentile(d90, 90))]
        summary[name] = tuple(float(np.median(kinds['scaled'][i])) for i in (0, 1))
        rows.append(row)
    print('\n== 2. Fig. 1.9: delay to an artificial perfect step on a dry force signal ==')
    print(f'step {size:.0f} N (mean dry force, mu 0.85 -> 0.15), 30 mph, {steps} step times; '
          '"added" = offset as in the report, "scaled" = force x 0.15/0.85 (eq. 1.1);')
    print('median delay to 50 % / 90 % of the step and p90 of the 90 % delay, ms ("miss" = '
          'never within 3 s: an added step leaves the road noise of dry asphalt on a')
    print('low mean, which the variance-based filters read as extra force). The report '
          'quotes ~250 ms for the QMF and accel-aided filters.')
    print(table(['filter', 'added 50%', 'added 90%', 'p90', 'scaled 50%', 'scaled 90%', 'p90'],
                rows))
    if plots:
        _plot_step(config, sim, size, ratio, outputs, out_dir / 'fig_1_9_step_delay.png')
    return summary


def _plot_step(config, sim, size, ratio, outputs, path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fs = config.sample_rate_hz
    k0 = round(15.0 * fs)
    s = slice(k0 - round(1.0 * fs), k0 + round(1.5 * fs))
    t = (np.arange(len(sim))[s] - k0) / fs * 1000.0
    level = float(sim.lateral_force_n.mean())
    ideal = np.where(t >= 0, level + size, level)
    figure, axes = plt.subplots(1, 2, figsize=(14, 5), sharey=True)
    for axis, kind in zip(axes, ('added', 'scaled'), strict=True):
        stepped = sim.lateral_force_n.copy()
        if kind == 'added':
            stepped[k0:] += size
        else:
            stepped[k0:] *= ratio
        axis.plot(t, stepped[s], color='0.8', lw=0.4, label='dry force with the step')
        axis.plot(t, ideal, 'k--', lw=1.0, label='perfect step')
        for name in SNR_FILTERS:
            axis.plot(t, outputs[(name, kind)][s], lw=1.2, label=name)
        axis.set_xlabel('time from the step [ms]')
        how = 'offset, as in Fig. 1.9' if kind == 'added' else 'x 0.15/0.85, eq. 1.1'
        axis.set_title(f'step {kind} ({how})')
    axes[0].set_ylabel('lateral force [N]')
    axes[0].set_ylim(sorted((level + 1.4 * size, level - 0.8 * size)))
    axes[1].legend(loc='upper right', fontsize=8)
    figure.suptitle('Time delays of the filters to a perfect dry -> ice step (Fig. 1.9), 30 mph')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    print(f'plot: {path}')


# --------------------------------------------------------------------------- 3. delays


@dataclass
class DelayResult:
    delays: dict[tuple[str, int], list[float]]
    """From the midpoint of the whole transition zone (``transition_zone``)."""
    blend_delays: dict[tuple[str, int], list[float]]
    """From the midpoint of the blend in which the true mu crosses LOW_FRICTION_MU."""
    pre_low: dict[tuple[str, int], int]
    """Runs already low when the wheel entered the zone (a false decision on dry)."""
    lows_before: dict[tuple[str, int], int]
    """Low decisions (0 -> 1) before the zone, all runs: on dry asphalt, false ones."""
    steady: list[tuple[str, SimBatch, _Joined]]


def delay_section(
    config: PipelineConfig, seeds: int, speeds: Sequence[int] = SPEEDS_MPH,
    transitions: Sequence[str] = tuple(TRANSITIONS), keep: bool = True,
    truck: TruckResponse | None = None,
) -> DelayResult:
    """`truck` replaces the scenarios' yaw and roll response."""
    fs = config.sample_rate_hz
    threshold = LOW_FRICTION_MU
    delays: dict[tuple[str, int], list[float]] = {}
    blend_delays: dict[tuple[str, int], list[float]] = {}
    pre_low: dict[tuple[str, int], int] = {}
    lows_before: dict[tuple[str, int], int] = {}
    steady = []
    for key in transitions:
        base = scenario(TRANSITIONS[key])
        if truck is not None:
            base = replace(base, truck=truck)
        start_m, end_m = transition_zone(base, threshold)
        middle = 0.5 * (start_m + end_m)
        blend_middle = 0.5 * sum(crossing_zone(base, threshold))
        for mph in speeds:
            values = []
            blend_values = []
            early = 0
            before = 0
            for seed in range(seeds):
                sim = simulate(at_speed(base, mph), seed=1000 * (seed + 1) + 10 * mph + len(key))
                out = run_pipeline(config, sim)
                x = sim.position_m
                k_mid = int(np.searchsorted(x, middle))
                k_blend = int(np.searchsorted(x, blend_middle))
                k_start = int(np.searchsorted(x, start_m))
                if out.low[k_start]:
                    early += 1
                before += len(rising_edges(out.low[:k_start]))
                after = np.flatnonzero(out.low[k_start:])
                decided = k_start + after[0] if after.size else None
                for store, k_ref in ((values, k_mid), (blend_values, k_blend)):
                    store.append(np.inf if decided is None else (decided - k_ref) / fs * 1000.0)
                if keep:
                    steady.append((f'transitions ({key})', sim, out))
            delays[(key, mph)] = values
            blend_delays[(key, mph)] = blend_values
            pre_low[(key, mph)] = early
            lows_before[(key, mph)] = before
    return DelayResult(delays, blend_delays, pre_low, lows_before, steady)


def print_delays(result: DelayResult, seeds: int) -> dict:
    print('\n== 3. Decision delay from the midpoint of the transition zone (ms) ==')
    print('zone: the whole transition from the last surface with mu >= 0.6 to the final '
          'surface (skid pad: dry 0.85 -> wet/soft-ice mix 0.40 -> ice 0.15, 330-395 m,')
    print('midpoint mu 0.40; packed snow: 0.85 -> 0.35 over 400-425 m, midpoint mu 0.60; '
          'wet 0.65 -> slush 0.45 over 400-430 m). "blend" columns: from the midpoint of')
    print('the single blend in which the true mu crosses 0.6 (skid pad 330-345 m, midpoint '
          'mu 0.625; the same zone for the others). Delay = sample where low_friction')
    print(f'turns 1 minus the sample where the wheel passes the midpoint (negative = before '
          f'it); {seeds} seeds per cell; "pre" = runs already low on entering the zone; '
          '"lows before" =')
    print('low decisions before the zone in all runs of the cell (on the dry asphalt of the '
          'skid pad and packed snow runs: false decisions; wet 0.65 lies in the hysteresis).')
    rows = []
    summary = {}
    for (key, mph), values in result.delays.items():
        p95 = percentile(values, 95)
        blend = result.blend_delays[(key, mph)]
        blend_p95 = percentile(blend, 95)
        summary[(key, mph)] = (p95, blend_p95)
        rows.append(
            [key, mph, fmt_ms(percentile(values, 50)), fmt_ms(p95), fmt_ms(max(values)),
             fmt_ms(percentile(blend, 50)), fmt_ms(blend_p95), result.pre_low[(key, mph)],
             result.lows_before[(key, mph)]]
        )
    print(table(['transition', 'mph', 'median', 'p95', 'max', 'blend median', 'blend p95',
                 'pre', 'lows before'], rows))
    return summary


def plot_delays(result: DelayResult, path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    keys = sorted({k for k, _ in result.delays})
    figure, axes = plt.subplots(1, len(keys), figsize=(4 * len(keys), 4), sharey=True)
    axes = np.atleast_1d(axes)
    for axis, key in zip(axes, keys, strict=True):
        speeds = sorted(m for k, m in result.delays if k == key)
        data = [np.clip(result.delays[(key, m)], -2000, 2000) for m in speeds]
        axis.boxplot(data, tick_labels=[str(m) for m in speeds], whis=(5, 95))
        axis.axhline(TARGETS['delay_p95_ms'], color='r', ls='--', lw=0.8)
        axis.axhline(0, color='0.5', lw=0.5)
        axis.set_title(key)
        axis.set_xlabel('speed [mph]')
    axes[0].set_ylabel('decision delay from zone midpoint [ms]')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    print(f'plot: {path}')


def plot_run(config: PipelineConfig, path: Path, name: str = 'skid_pad_30mph',
             mph: float = 30, seed: int = 1) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    sim = simulate(at_speed(scenario(name), mph), seed=seed)
    out = run_pipeline(config, sim)
    fs = config.sample_rate_hz
    t = np.arange(len(sim)) / fs
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(11, 8))
    axes[0].plot(t, sim.lateral_force_n, lw=0.3, color='0.6', label='raw force')
    axes[0].plot(t, out.filtered, lw=1.0, label='filtered force')
    axes[0].set_ylabel('force [N]')
    axes[0].legend(loc='upper right')
    axes[1].plot(t, np.where(out.valid, out.mu, np.nan), lw=1.0, label='mu estimate')
    axes[1].plot(t, sim.mu_true, 'k--', lw=0.8, label='true mu')
    axes[1].axhline(config.detector.mu_on_below, color='r', lw=0.6)
    axes[1].set_ylabel('mu')
    axes[1].legend(loc='upper right')
    axes[2].step(t, out.low, where='post')
    axes[2].set_ylabel('low friction')
    axes[2].set_xlabel('time [s]')
    axes[0].set_title(f'{name} at {mph} mph, seed {seed}')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    print(f'plot: {path}')


# --------------------------------------------------------------------------- 4. false alarms


@dataclass
class FalseResult:
    per_speed: dict[int, tuple[int, float, float]]
    """mph -> (false decisions, hours, fraction of time low)."""
    valid: dict[int, float]
    """mph -> fraction of the dry samples with a valid estimate (the applicator is off
    where it is not: a gate that closes often hides false decisions and ice alike)."""
    ice: list[tuple[int, int, int, float, float]]
    """per seed: (rising, falling, switches, first low [s], share low after first low)."""
    steady: list[tuple[str, SimBatch, _Joined]]


def false_section(
    config: PipelineConfig, seeds: int, duration_s: float,
    speeds: Sequence[int] = SPEEDS_MPH, ice_seeds: int | None = None, keep_s: float = 600.0,
    dry_base: Scenario | None = None, wheel: WheelParameters | None = None,
) -> FalseResult:
    """`dry_base` replaces long_dry_drive and `wheel` the simulator's parameters."""
    fs = config.sample_rate_hz
    base = (dry_base or scenario('long_dry_drive')).with_duration(duration_s)
    per_speed = {}
    valid = {}
    steady = []
    for mph in speeds:
        count = 0
        low_share = []
        valid_share = []
        for seed in range(seeds):
            sim = simulate(at_speed(base, mph), seed=500 + 31 * seed + mph, params=wheel)
            out = run_pipeline(config, sim)
            count += len(rising_edges(out.low))
            low_share.append(out.low.mean())
            valid_share.append(out.valid.mean())
            if keep_s > 0:
                keep = slice(0, round(keep_s * fs))
                steady.append(('long_dry_drive', _slice_sim(sim, keep), _slice_out(out, keep)))
        per_speed[mph] = (count, seeds * duration_s / 3600.0, float(np.mean(low_share)))
        valid[mph] = float(np.mean(valid_share))
    ice = []
    ice_base = scenario('icy_road_steering')
    for seed in range(seeds if ice_seeds is None else ice_seeds):
        sim = simulate(ice_base, seed=ice_base.seed + 13 * seed)
        out = run_pipeline(config, sim)
        rise, fall = rising_edges(out.low), falling_edges(out.low)
        first = rise[0] if rise.size else len(sim)
        share = float(out.low[first:].mean()) if first < len(sim) else 0.0
        ice.append((len(rise), len(fall), len(rise) + len(fall), first / fs, share))
        steady.append(('icy_road_steering', sim, out))
    return FalseResult(per_speed, valid, ice, steady)


def _slice_sim(sim: SimBatch, s: slice) -> SimBatch:
    return SimBatch(**{k: getattr(sim, k)[s] for k in SimBatch.__dataclass_fields__})


def _slice_out(out: _Joined, s: slice) -> _Joined:
    return _Joined(out.mu[s], out.low[s], out.valid[s], out.filtered[s], out.mu_sigma[s], [])


def print_false(result: FalseResult) -> dict:
    print('\n== 4a. False low-friction decisions on dry road (long_dry_drive) ==')
    print('rough patches, bumps, lane changes every 45 s, curves, slow-downs to 25 mph; '
          'base speed replaced; a false decision = low_friction turning 0 -> 1.')
    rows = []
    total = 0
    hours = 0.0
    for mph, (count, h, share) in result.per_speed.items():
        rows.append([mph, f'{h:.2f}', count, f'{count / h:.1f}', f'{100 * share:.3f}',
                     f'{100 * result.valid[mph]:.1f}'])
        total += count
        hours += h
    print(table(['mph', 'hours', 'false', 'per hour', '% time low', '% valid'], rows))
    print(f'all speeds: {total} false decisions in {hours:.2f} h = {total / hours:.2f} / h')
    print('\n== 4b. Icy road with steering (icy_road_steering, 240 s, 25 mph) ==')
    rows = [
        [i, r, f, s, f'{t:.2f}', f'{100 * share:.2f}']
        for i, (r, f, s, t, share) in enumerate(result.ice)
    ]
    print(table(['seed', 'low 0->1', 'false high 1->0', 'switches', 'first low s',
                 '% low after'], rows))
    flaps = sum(r[1] for r in result.ice)
    print(f'false "high" decisions on ice: {flaps} (no flapping if 0)')
    return {'dry_false': total, 'dry_hours': hours, 'ice_false_high': flaps}


# --------------------------------------------------------------------------- 5. RMSE


def rmse_section(
    config: PipelineConfig, runs: Sequence[tuple[str, SimBatch, _Joined]]
) -> dict:
    fs = config.sample_rate_hz
    groups: dict[str, list[np.ndarray]] = {}
    level_groups: dict[str, list[np.ndarray]] = {}
    sources: dict[str, list[np.ndarray]] = {}
    for label, sim, out in runs:
        mask = steady_mask(sim, out.valid, fs)
        if not mask.any():
            continue
        level = _detector_level(config, out)
        sources.setdefault(label, []).append(out.mu[mask] - sim.mu_true[mask])
        for mu_value in np.unique(np.round(sim.mu_true[mask], 3)):
            where = mask & (np.abs(sim.mu_true - mu_value) < 1e-6)
            key = f'{mu_value:.2f}'
            groups.setdefault(key, []).append(out.mu[where] - sim.mu_true[where])
            level_groups.setdefault(key, []).append(level[where] - sim.mu_true[where])
    print('\n== 5. mu RMSE on steady segments ==')
    print(f'steady = valid, >= {START_S:.0f} s into the run and >= {SETTLE_S:.0f} s after the '
          'last change of the true mu (so transition zones and the settling after them are')
    print('excluded; manoeuvres are not); runs of sections 3-4 (dry drive: first 10 min of '
          'each). "published" = Estimate.mu (filter node output; the detector tests '
          'filtered_force / F_N);')
    print('"detector level" = the change detector\'s reference level (information only).')
    rows = []
    all_err, all_level = [], []
    for key in sorted(groups, key=float):
        err = np.concatenate(groups[key])
        lev = np.concatenate(level_groups[key])
        lev = lev[np.isfinite(lev)]
        all_err.append(err)
        all_level.append(lev)
        rows.append([key, err.size, f'{err.mean():+.3f}', f'{np.sqrt(np.mean(err**2)):.3f}',
                     f'{np.sqrt(np.mean(lev**2)):.3f}'])
    err = np.concatenate(all_err)
    lev = np.concatenate(all_level)
    rows.append(['all', err.size, f'{err.mean():+.3f}', f'{np.sqrt(np.mean(err**2)):.3f}',
                 f'{np.sqrt(np.mean(lev**2)):.3f}'])
    print(table(['true mu', 'samples', 'bias', 'RMSE published', 'RMSE det. level'], rows))
    rows = []
    for label, parts in sources.items():
        e = np.concatenate(parts)
        rows.append([label, e.size, f'{e.mean():+.3f}', f'{np.sqrt(np.mean(e**2)):.3f}'])
    print(table(['runs', 'samples', 'bias', 'RMSE published'], rows))
    return {'rmse': float(np.sqrt(np.mean(err**2))),
            'rmse_level': float(np.sqrt(np.mean(lev**2)))}


def _detector_level(config: PipelineConfig, out: _Joined) -> np.ndarray:
    detector = ChangeDetector(
        config.detector, config.sample_rate_hz,
        filter_delay_samples(config.filter, config.sample_rate_hz),
    )
    filtered_mu = out.filtered / config.friction.normal_force_n
    return detector.process(filtered_mu, out.valid, out.mu_sigma).level


# --------------------------------------------------------------------------- 6. throughput


def throughput_section(config: PipelineConfig, params: Path, seconds: float) -> dict:
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        pinned = 'pinned to one CPU'
    except (AttributeError, OSError):
        pinned = 'not pinned'
    base = scenario('long_dry_drive').with_duration(seconds)
    sim = simulate(base, seed=99)
    n = len(sim)
    rows = []
    result = {}
    for batch in (4096, 400, 40):
        start = time.perf_counter()
        run_pipeline(config, sim, batch)
        elapsed = time.perf_counter() - start
        rows.append([f'FrictionPipeline, batch {batch}', f'{n / elapsed:,.0f}'])
        result[f'pipeline_{batch}'] = n / elapsed
    fs_batch = 400
    steering, estimation, detection = (
        SteeringStage(config), EstimationStage(config), DetectionStage(config)
    )
    spent = [0.0, 0.0, 0.0]
    for begin in range(0, n, fs_batch):
        s = slice(begin, begin + fs_batch)
        t0 = time.perf_counter()
        force, flags = steering.process(sim.lateral_force_n[s], sim.lateral_accel_mps2[s],
                                        sim.vertical_accel_mps2[s], sim.speed_mps[s], None)
        t1 = time.perf_counter()
        estimate = estimation.process(force, sim.vertical_accel_mps2[s], sim.speed_mps[s], flags)
        t2 = time.perf_counter()
        detection.process(estimate.filtered_force_n / config.friction.normal_force_n,
                          estimate.valid, estimate.mu_sigma)
        t3 = time.perf_counter()
        spent[0] += t1 - t0
        spent[1] += t2 - t1
        spent[2] += t3 - t2
    for name, s in zip(('SteeringStage', 'EstimationStage', 'DetectionStage'), spent,
                       strict=True):
        rows.append([f'{name}, batch {fs_batch}', f'{n / s:,.0f}'])
    with tempfile.TemporaryDirectory() as folder:
        source = Path(folder) / 'run.csv'
        columns = {
            'time_s': sim.time_s,
            'lateral_force_n': sim.lateral_force_n,
            'lateral_accel_mps2': sim.lateral_accel_mps2,
            'vertical_accel_mps2': sim.vertical_accel_mps2,
            'speed_mps': sim.speed_mps,
        }
        np.savetxt(source, np.column_stack(list(columns.values())), delimiter=',',
                   header=','.join(columns), comments='', fmt='%.6f')
        start = time.perf_counter()
        code = offline_main(['--params-file', str(params), '--input', str(source),
                             '--output', str(Path(folder) / 'out.csv')])
        elapsed = time.perf_counter() - start
    rows.append([f'offline end to end (CSV in/out, exit {code})', f'{n / elapsed:,.0f}'])
    result['offline'] = n / elapsed
    print(f'\n== 6. Throughput ({n:,} samples = {seconds:.0f} s at 400 Hz, {pinned}) ==')
    print(table(['what', 'samples/s'], rows))
    return result


# --------------------------------------------------------------------------- 7. comparison


def variants(config: PipelineConfig) -> dict[str, PipelineConfig]:
    """The report's filters and detector, the previous defaults and the options."""
    f, d, st = config.filter, config.detector, config.steering
    lrt = replace(d, method='lrt')
    report_detector = replace(lrt, threshold=30.0, test_window_s=0.25)
    old_validity = replace(config, steering=replace(st, gate_force_n=0.0),
                           validity=replace(config.validity, window_s=0.5, min_coverage=0.5))
    return {
        'default': config,
        'previous default (constant weighted threshold 10)': replace(
            config, detector=replace(d, weighted_speed_exponent=0.0)),
        'threshold speed exponent 1': replace(
            config, detector=replace(d, weighted_speed_exponent=1.0)),
        'threshold speed exponent 3': replace(
            config, detector=replace(d, weighted_speed_exponent=3.0)),
        'threshold speed exponent 2, no upper speed limit': replace(
            config, detector=replace(d, weighted_max_speed_mps=100.0)),
        'earlier default (gamma 0.8, LRT 0.75 s / 45, no gate)': replace(
            old_validity, filter=replace(f, fused=replace(f.fused, variance_gain=0.8)),
            detector=lrt,
        ),
        'filter biased_qmf': replace(config, filter=replace(f, filter_type='biased_qmf')),
        'filter accel_aided': replace(config, filter=replace(f, filter_type='accel_aided')),
        'filter hann_mean': replace(config, filter=replace(f, filter_type='hann_mean')),
        'filter butterworth 1 Hz': replace(config, filter=replace(f, filter_type='butterworth')),
        'fused gamma 0.8, enter 0.62': replace(
            config, filter=replace(f, fused=replace(f.fused, variance_gain=0.8)),
            detector=replace(d, weighted_enter_margin=0.02),
        ),
        'weighted enter 0.62': replace(config, detector=replace(d, weighted_enter_margin=0.02)),
        'weighted enter 0.66': replace(config, detector=replace(d, weighted_enter_margin=0.06)),
        'weighted threshold 6 at 30 mph': replace(
            config, detector=replace(d, weighted_threshold=6.0)),
        'weighted threshold 16 at 30 mph': replace(
            config, detector=replace(d, weighted_threshold=16.0)),
        'no steering gate': replace(config, steering=replace(st, gate_force_n=0.0)),
        'steering gate at every speed': replace(
            config, steering=replace(st, gate_below_speed_mps=100.0)),
        'steering gate below 11 m/s (24.6 mph)': replace(
            config, steering=replace(st, gate_below_speed_mps=11.0)),
        'steering gate 90 N': replace(config, steering=replace(st, gate_force_n=90.0)),
        'detector LRT 0.75 s / 45': replace(config, detector=lrt),
        'detector LRT 0.25 s / 30 (report-like)': replace(config, detector=report_detector),
        'detector cusum': replace(config, detector=replace(d, method='cusum')),
        'cross-axis removal': replace(config, steering=replace(st, cross_axis_removal=True)),
        'cross-axis removal, lead 1.2 Hz': replace(
            config, steering=replace(st, cross_axis_removal=True, lead_response_hz=1.2)),
        **relative_variants(config),
    }


RELATIVE_OPTION = {'model': 'relative', 'lead_response_hz': 1.2, 'regression_cutoff_hz': 1.0,
                   'scale_time_constant_s': 600.0, 'initial_gain_m': 20.0,
                   'cross_axis_removal': True}
"""The relative steering model as the README describes it (lead: the simulator's truck)."""


def relative_variants(config: PipelineConfig) -> dict[str, PipelineConfig]:
    """The relative steering option, with the detector threshold 8 it was tried with, and
    its sensitivity to the lead, the cross-axis removal, k0 and the gate."""
    option = replace(config.steering, **RELATIVE_OPTION)
    threshold_8 = replace(config.detector, weighted_threshold=8.0)
    rows = {
        'relative option, threshold 8': replace(config, steering=option, detector=threshold_8),
        'relative option, threshold 10': replace(config, steering=option),
    }
    for name, change in (
        ('lead 0.9 Hz', {'lead_response_hz': 0.9}),
        ('lead 1.6 Hz', {'lead_response_hz': 1.6}),
        ('no lead', {'lead_response_hz': 0.0}),
        ('no cross-axis removal', {'cross_axis_removal': False}),
        ('k0 0 m', {'initial_gain_m': 0.0}),
        ('no gate', {'gate_relative': 0.0}),
    ):
        rows[f'relative option, {name}, threshold 8'] = replace(
            config, steering=replace(option, **change), detector=threshold_8)
    return rows


def compare_section(config: PipelineConfig, seeds: int, duration_s: float) -> None:
    print('\n== 7. Comparison of methods (smaller runs: '
          f'{seeds} seeds per transition and speed, {duration_s / 60:.0f} min dry per speed) ==')
    rows = []
    for name, variant in variants(config).items():
        delays = delay_section(variant, seeds, TARGET_SPEEDS_MPH, TARGET_TRANSITIONS, False)
        worst = max(percentile(v, 95) for v in delays.delays.values())
        pooled = [x for v in delays.delays.values() for x in v]
        false = false_section(variant, 1, duration_s, SPEEDS_MPH, ice_seeds=1, keep_s=0.0)
        fa = sum(c for c, _, _ in false.per_speed.values())
        hours = sum(h for _, h, _ in false.per_speed.values())
        flaps = sum(r[1] for r in false.ice)
        per_speed = ' '.join(f'{c / h:.0f}' for c, h, _ in false.per_speed.values())
        valid = ' '.join(f'{100 * false.valid[m]:.0f}' for m in (10, 20))
        before = sum(delays.lows_before.values())
        rows.append([name, fmt_ms(percentile(pooled, 50)), fmt_ms(percentile(pooled, 95)),
                     fmt_ms(worst), before, f'{fa / hours:.1f}', per_speed, valid, flaps])
    print('delays: skid pad and packed snow at 20-50 mph ("dry lows before": false low '
          'decisions on their dry approach); false/h: long_dry_drive, 10/20/30/40/50 mph')
    print(table(['variant', 'delay median', 'p95 pooled', 'worst cell p95', 'dry lows before',
                 'false/h dry',
                 'false/h by speed', '% valid 10 20 mph', 'ice 1->0'], rows))


# --------------------------------------------------------------------------- 8. causes


def simulator_steering_scale(sc: Scenario, wheel: WheelParameters, mph: float) -> float:
    """d F_lat / d a_y [N/(m/s^2)] of the simulator on dry asphalt: the path curvature
    a_y / v^2 changes the slip angle by lever * a_y / v^2 (section 2.2)."""
    v = mph_to_mps(mph)
    return (SURFACE_FRICTION['dry_asphalt'] * sc.normal_force_n * wheel.slip_sensitivity
            * wheel.wheel_lever_m / (wheel.slip_angle_rad * v * v))


def causes_section(config: PipelineConfig, seeds: int, duration_s: float,
                   mph: int = 20) -> None:
    """False decisions at `mph` with one cause taken out of long_dry_drive at a time."""
    print(f'\n== 8. What the false decisions at {mph} mph come from ({seeds} seeds x '
          f'{duration_s / 3600:.1f} h of long_dry_drive per row) ==')
    dry = scenario('long_dry_drive')
    steady_speed = replace(dry, speed_changes=())
    wheel = WheelParameters()
    fast_accel = replace(wheel, vehicle_response_hz=6.0)
    no_sway = replace(wheel, body_sway_std_mps2=0.0)
    st = config.steering
    true_scale = simulator_steering_scale(dry, wheel, mph)
    fixed_steering = replace(st, initial_scale_n_per_mps2=true_scale,
                             scale_prior_accel_std_mps2=1.0e3)
    fixed = replace(config, steering=fixed_steering)
    fixed_no_gate = replace(config, steering=replace(fixed_steering, gate_force_n=0.0))
    rows_in = [
        ('default', config, dry, wheel),
        ('no lane changes', config, replace(dry, lane_changes=()), wheel),
        ('no manoeuvres, no bumps (rough road only)', config,
         replace(dry, lane_changes=(), curves=(), speed_changes=(), bumps=()), wheel),
        (f'accelerometer response 6 Hz (simulator {wheel.vehicle_response_hz:g} Hz)',
         config, dry, fast_accel),
        (f'no speed changes (constant {mph} mph)', config, steady_speed, wheel),
        ('... and no body sway in the accelerometer', config, steady_speed, no_sway),
        (f'... and the scale fixed at the simulator\'s {true_scale:.0f} N/(m/s^2)',
         fixed, steady_speed, no_sway),
        ('no speed changes, the simulator\'s scale, with body sway', fixed, steady_speed,
         wheel),
        ('... and no steering gate', fixed_no_gate, steady_speed, wheel),
    ]
    rows = []
    for name, variant, base, params in rows_in:
        result = false_section(variant, seeds, duration_s, (mph,), ice_seeds=0, keep_s=0.0,
                               dry_base=base, wheel=params)
        count, hours, share = result.per_speed[mph]
        rows.append([name, count, f'{count / hours:.1f}', f'{100 * share:.3f}'])
    print(table(['long_dry_drive variant', 'false', 'per hour', '% time low'], rows))


# --------------------------------------------------------------------------- main


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='short run (fewer seeds, 10 min)')
    parser.add_argument('--out-dir', type=Path, default=WORKSPACE_ROOT / 'results' / 'friction',
                        help='directory for the PNG plots (default: results/friction/)')
    parser.add_argument('--params-file', type=Path, default=DEFAULT_PARAMS,
                        help='ROS 2 parameters file (default: config/friction.yaml)')
    parser.add_argument('--seeds', type=int, help='seeds per transition and speed')
    parser.add_argument('--dry-hours', type=float, help='hours of dry driving per speed and seed')
    parser.add_argument('--sections',
                        default='snr,step,delay,false,rmse,throughput,compare,causes',
                        help='comma-separated sections to run')
    parser.add_argument('--no-plots', action='store_true')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    sections = set(args.sections.split(','))
    config = load_pipeline_config(args.params_file)
    seeds = args.seeds or (3 if args.quick else 20)
    dry_s = 3600.0 * (args.dry_hours or (1 / 6 if args.quick else 1.0))
    dry_seeds = 1 if args.quick else 2
    plots = not args.no_plots
    if plots:
        args.out_dir.mkdir(parents=True, exist_ok=True)
    print(f'friction benchmark: params {args.params_file}, filter {config.filter.filter_type}, '
          f'detector {config.detector.method}, {"quick" if args.quick else "full"} run')
    started = time.perf_counter()
    summary: dict = {}
    if 'snr' in sections:
        summary['snr'] = snr_section(config, 2 if args.quick else 6, args.out_dir, plots)
    if 'step' in sections:
        summary['step'] = step_section(config, 5 if args.quick else 20, args.out_dir, plots)
    steady: list = []
    if 'delay' in sections:
        delays = delay_section(config, seeds)
        summary['delay'] = print_delays(delays, seeds)
        summary['dry_lows_before'] = sum(
            n for (key, _), n in delays.lows_before.items() if key in TARGET_TRANSITIONS)
        steady += delays.steady
        if plots:
            plot_delays(delays, args.out_dir / 'decision_delays.png')
            plot_run(config, args.out_dir / 'skid_pad_30mph_run.png')
    if 'false' in sections:
        false = false_section(config, dry_seeds, dry_s, ice_seeds=3 if args.quick else 6)
        summary['false'] = print_false(false)
        steady += false.steady
    if 'rmse' in sections and steady:
        summary['rmse'] = rmse_section(config, steady)
    if 'throughput' in sections:
        summary['throughput'] = throughput_section(
            config, args.params_file, 120.0 if args.quick else 600.0
        )
    if 'compare' in sections:
        compare_section(config, 2 if args.quick else 4, 600.0 if args.quick else 1200.0)
    if 'causes' in sections:
        causes_section(config, dry_seeds, dry_s)
    _print_targets(summary)
    print(f'\nbenchmark time {time.perf_counter() - started:.0f} s')
    return 0


def _print_targets(summary: dict) -> None:
    print('\n== Targets (defaults of config/friction.yaml) ==')
    rows = []
    if 'delay' in summary:
        for which, label in ((0, 'zone midpoint'), (1, 'blend midpoint')):
            cells = {k: v[which] for k, v in summary['delay'].items()
                     if k[0] in TARGET_TRANSITIONS and k[1] in TARGET_SPEEDS_MPH}
            worst_key = max(cells, key=cells.get)
            worst = cells[worst_key]
            rows.append([f'delay p95 <= 150 ms from the {label} (20-50 mph, skid pad & '
                         'packed snow)',
                         f'worst {fmt_ms(worst)} ms ({worst_key[0]} {worst_key[1]} mph)',
                         status(worst <= TARGETS['delay_p95_ms'])])
            for key in TARGET_TRANSITIONS:
                rows.append([f'  {key} p95 by speed',
                             ' '.join(f'{m}:{fmt_ms(cells[(key, m)])}'
                                      for m in TARGET_SPEEDS_MPH), ''])
        rows.append(['  false low decisions on the dry approach of those runs (10-50 mph)',
                     str(summary['dry_lows_before']), status(summary['dry_lows_before'] == 0)])
    if 'false' in summary:
        f = summary['false']
        rows.append(['zero false low decisions, dry 10-50 mph',
                     f'{f["dry_false"]} in {f["dry_hours"]:.1f} h',
                     status(f['dry_false'] == 0)])
        rows.append(['no false high / flapping on icy_road_steering',
                     f'{f["ice_false_high"]} false high', status(f['ice_false_high'] == 0)])
    if 'rmse' in summary:
        r = summary['rmse']
        rows.append(['mu RMSE <= 0.03 on steady segments', f'{r["rmse"]:.3f} '
                     f'(detector level {r["rmse_level"]:.3f})', status(r['rmse'] <= 0.03)])
    if 'throughput' in summary:
        t = summary['throughput']
        rows.append(['offline >= 80,000 samples/s on one core', f'{t["offline"]:,.0f}',
                     status(t['offline'] >= TARGETS['offline_samples_per_s'])])
    print(table(['target', 'measured', 'status'], rows))


if __name__ == '__main__':
    raise SystemExit(main())

"""A shift's totals from its record: distance, lane-miles treated, pounds by material,
time below 15 °F (report §3.2), friction statistics and the quality of the inputs."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from applicator_control.treatment_record.accounting import MaterialAccount
from applicator_control.treatment_record.geopackage import iso_time
from applicator_control.treatment_record.segmenter import Decision, Flag, SegmentRecord
from snowplow_runtime.units import METRES_PER_MILE, celsius_to_fahrenheit, fahrenheit_to_celsius

COLD_BELOW_F = 15.0
"""Spot treatment applies below this pavement temperature (report §3.2)."""
MU_LOW = 0.6
"""Friction below this is low (report §3.2)."""


@dataclass(frozen=True)
class ShiftSummary:
    """The totals and statistics of one shift."""

    shift: str
    runs: int
    account: MaterialAccount
    start_time: float
    end_time: float
    driven_s: float
    time_below_cold_s: float          # pavement below COLD_BELOW_F
    mu_mean: float                    # distance-weighted, over segments with a valid mean
    mu_min: float
    mu_percentiles: tuple[float, float, float]  # 10, 50, 90 % of the road
    low_friction_m: float             # road with a segment mean below MU_LOW
    decision_m: dict[str, float]      # road by decision
    pavement_c: tuple[float, float]   # min, mean
    air_c: tuple[float, float]
    flagged_m: dict[str, float]       # road by quality flag


def _weighted_percentiles(values: np.ndarray, weights: np.ndarray,
                          shares: Sequence[float]) -> tuple[float, ...]:
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    return tuple(float(values[order][np.searchsorted(cumulative, s * cumulative[-1])])
                 for s in shares)


def min_mean(values: np.ndarray, weights: np.ndarray) -> tuple[float, float]:
    """Min and weighted mean of the finite `values` (NaN, NaN if none; equal weights
    when theirs sum to 0)."""
    good = np.isfinite(values)
    if not good.any():
        return math.nan, math.nan
    w = weights[good] if weights[good].sum() > 0 else np.ones(good.sum())
    return float(values[good].min()), float(np.average(values[good], weights=w))


def summarize(shift: str, records: Sequence[SegmentRecord], runs: int) -> ShiftSummary:
    """Totals of `records` (the segments of a shift, in order)."""
    account = MaterialAccount().add_all(records)
    length = np.array([r.length_m for r in records])
    duration = np.array([r.duration_s for r in records])
    mu = np.array([r.mu_mean for r in records])
    pavement = np.array([r.pavement_temp_c for r in records])
    air = np.array([r.air_temp_c for r in records])
    valid = np.isfinite(mu) & (length > 0)
    if valid.any():
        mu_mean = float(np.average(mu[valid], weights=length[valid]))
        mu_min = float(np.nanmin([r.mu_min for r in records]))
        percentiles = _weighted_percentiles(mu[valid], length[valid], (0.1, 0.5, 0.9))
    else:
        mu_mean = mu_min = math.nan
        percentiles = (math.nan,) * 3
    cold = pavement < fahrenheit_to_celsius(COLD_BELOW_F)  # NaN compares False
    return ShiftSummary(
        shift=shift, runs=runs, account=account,
        start_time=records[0].start_time if records else math.nan,
        end_time=records[-1].end_time if records else math.nan,
        driven_s=float(duration.sum()), time_below_cold_s=float(duration[cold].sum()),
        mu_mean=mu_mean, mu_min=mu_min, mu_percentiles=percentiles,
        low_friction_m=float(length[valid & (mu < MU_LOW)].sum()),
        decision_m={d.name: float(sum(r.length_m for r in records if r.decision == d))
                    for d in Decision},
        pavement_c=min_mean(pavement, duration), air_c=min_mean(air, duration),
        flagged_m={f.name.lower(): float(sum(r.length_m for r in records if r.flags & f))
                   for f in Flag})


def _temperature(pair: tuple[float, float]) -> str:
    low, mean = pair
    if math.isnan(low):
        return 'none recorded'
    return (f'min {celsius_to_fahrenheit(low):.1f} °F ({low:.1f} °C), '
            f'mean {celsius_to_fahrenheit(mean):.1f} °F ({mean:.1f} °C)')


def summary_lines(s: ShiftSummary) -> list[str]:
    """The shift report as text."""
    a = s.account
    if not a.segments:
        return [f'shift {s.shift}: no segments recorded']
    lines = [
        f'shift {s.shift}: {iso_time(s.start_time)} to {iso_time(s.end_time)}, '
        f'{a.segments} segments, {s.runs} logger run(s)',
        f'  distance          {a.distance_m / 1000.0:.3f} km '
        f'({a.distance_m / METRES_PER_MILE:.3f} mi) in {s.driven_s / 60.0:.1f} min',
        f'  treated           {a.lane_miles_treated:.3f} lane-miles '
        f'({a.treated_m / 1000.0:.3f} km), relay ON {a.time_on_s / 60.0:.1f} min',
        f'  material placed   {a.total_lb:.1f} lb',
    ]
    lines += [f'    {material:<18}{lb:.1f} lb' for material, lb in sorted(a.pounds.items())]
    lines += [
        f'  pavement below {COLD_BELOW_F:g} °F for {s.time_below_cold_s / 60.0:.1f} min; '
        f'pavement {_temperature(s.pavement_c)}; air {_temperature(s.air_c)}',
    ]
    if math.isnan(s.mu_mean):
        lines.append('  friction          no valid estimate')
    else:
        p10, p50, p90 = s.mu_percentiles
        lines.append(f'  friction          mean μ {s.mu_mean:.2f}, min {s.mu_min:.2f}; '
                     f'10/50/90 % of the road below {p10:.2f} / {p50:.2f} / {p90:.2f}; '
                     f'{s.low_friction_m / 1000.0:.3f} km below μ {MU_LOW:g}')
    decided = ', '.join(f'{name} {m / 1000.0:.3f} km' for name, m in s.decision_m.items())
    lines.append(f'  decision          {decided}')
    flagged = ', '.join(f'{name} {m / 1000.0:.3f} km' for name, m in s.flagged_m.items() if m)
    lines.append(f'  flagged road      {flagged or "none"}')
    return lines

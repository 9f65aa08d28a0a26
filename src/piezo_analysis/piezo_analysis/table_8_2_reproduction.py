"""Table 8.2 reproduced from synthetic traces of the three setups of Table 8.1.

Synthetic tyre: the brush model under the leading-edge-skewed parabolic pressure of
section 7.3.1 (parabolic_brush_deflection, eq. 5.10-5.16), one tread stiffness bk for the
tyre, mu = 1 on carpet and a lower mu on the floor, F_z from eq. 6.1, the circuit of
section 7.1 and white noise. With these the runs that the report flags as sliding along
the whole patch have x_s < ~0.4 (2a), where the profile peaks ahead of the patch centre and
the fit returns beta < 1, as the report's do.

Procedure, as in chapter 8: f(x) from the 0 deg run of each setup; the slip map calibrated
on the carpet runs (4, 8, 12 deg; section 8.1); bk calibrated on the carpet 4 deg run with
mu = 1; then slip and mu of every run. A run's values are the means over its patches; it
counts as sliding when most of its patches are flagged.
"""

from dataclasses import dataclass, field

import numpy as np

from piezo_analysis.friction_estimation import (
    SlipMap,
    calibrate_bk,
    calibrate_slip_map,
    estimate_mu,
)
from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchResult,
    PatchStatus,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.report_chapter8 import REPORT_RUNS, ReportRun
from piezo_analysis.synthetic_trace import PatchSpec, SensorModel, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import parabolic_brush_deflection, sliding_parameter_theta
from piezo_analysis.vertical_load import pound_force_to_newtons, wheel_vertical_force_n


@dataclass(frozen=True)
class SyntheticTyre:
    """Ground truth of the synthetic runs."""

    bk_n_per_m2: float = 230_000.0
    mu_carpet: float = 1.0
    mu_floor: float = 0.62
    contact_length_m: dict[int, float] = field(default_factory=lambda: {100: 0.09, 80: 0.085})
    """Patch length per weight [lb] (section 8.1: about 0.09 m; section 8.3: about 0.085 m)."""
    lateral_gain_v_per_m: float = 700.0
    pressure_skew: float = 0.3

    def mu(self, surface: str) -> float:
        return self.mu_carpet if surface == "carpet" else self.mu_floor

    def lateral_sign(self, run: ReportRun) -> float:
        """-1 where the report's alpha is negative (stresses add), +1 otherwise."""
        return float(np.sign(run.alpha))


@dataclass(frozen=True)
class ReproducedRun:
    """Table 8.2 row from synthetic traces next to the report's run."""

    run: ReportRun
    fz_n: float
    true_sliding_start_m: float
    alpha_v_per_m: float
    beta: float
    sliding_start_m: float
    contact_length_m: float
    slip_estimate_deg: float
    mu_estimated_slip: float
    mu_actual_slip: float
    true_mu: float
    whole_patch_sliding: bool
    patches: int


@dataclass(frozen=True)
class Table82Reproduction:
    rows: list[ReproducedRun]
    slip_map: SlipMap
    bk_n_per_m2: float
    tyre: SyntheticTyre


def _true_sliding_start(two_a: float, slip_rad: float, theta: float, skew: float) -> float:
    """First position where the brush profile leaves the static line S x."""
    x = np.linspace(0.0, two_a, 4001)
    d = parabolic_brush_deflection(x, two_a, slip_rad, theta, skew)
    leaving = np.flatnonzero(np.tan(slip_rad) * x - d > 1e-12 * two_a)
    return float(x[leaving[0]]) if leaving.size else two_a


def synthetic_run_trace(tyre: SyntheticTyre, run: ReportRun | None, surface: str,
                        weight_lb: int, slip_deg: float, timing: TraceTiming, noise_v: float,
                        rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(time [s], voltage [V]) of a synthetic run of the tyre; `run` (None: zero slip)
    gives the sign of the lateral signal."""
    fz = wheel_vertical_force_n(pound_force_to_newtons(weight_lb))
    two_a = tyre.contact_length_m[weight_lb]
    sign = tyre.lateral_sign(run) if run is not None else -1.0
    sensor = SensorModel(lateral_gain_v_per_m=sign * tyre.lateral_gain_v_per_m,
                         pressure_skew=tyre.pressure_skew)
    lateral = None
    if slip_deg != 0.0:
        theta = sliding_parameter_theta(two_a, tyre.bk_n_per_m2, tyre.mu(surface), fz)
        slip = float(np.radians(slip_deg))

        def lateral(x: np.ndarray) -> np.ndarray:
            return parabolic_brush_deflection(x, two_a, slip, theta, tyre.pressure_skew)

    trace = synthetic_trace(PatchSpec(two_a, fz, lateral, sensor), timing, noise_v=noise_v,
                            bias_v=0.01, rng=rng)
    return trace.time_s, trace.voltage_v


def _mean(results: list[PatchResult], name: str) -> float:
    values = [getattr(r, name) for r in results]
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def reproduce_table_8_2(noise_v: float = 0.002, seed: int = 0, revolutions: int = 4,
                        tyre: SyntheticTyre | None = None) -> Table82Reproduction:
    """Run the chapter 8 procedure on synthetic traces of every run of Table 8.1."""
    tyre = tyre or SyntheticTyre()
    rng = np.random.default_rng(seed)
    timing = TraceTiming(revolutions=revolutions)
    per_run: dict[ReportRun, list[PatchResult]] = {}
    for setup in dict.fromkeys((r.surface, r.weight_lb) for r in REPORT_RUNS):
        surface, weight = setup
        t, v = synthetic_run_trace(tyre, None, surface, weight, 0.0, timing, noise_v, rng)
        zero_slip = fit_reference_profile(t, v)
        params = AnalysisParams(zero_slip=zero_slip,
                                fz_n=wheel_vertical_force_n(pound_force_to_newtons(weight)))
        for run in (r for r in REPORT_RUNS if (r.surface, r.weight_lb) == setup):
            t, v = synthetic_run_trace(tyre, run, surface, weight, run.slip_deg, timing,
                                       noise_v, rng)
            per_run[run] = [r for r in analyze_trace(t, v, params) if r.status is PatchStatus.OK]
    carpet = [r for r in REPORT_RUNS if r.surface == "carpet"]
    slip_map = calibrate_slip_map([_mean(per_run[r], "alpha_v_per_m") for r in carpet],
                                  [r.slip_deg for r in carpet])
    reference = next(r for r in carpet if r.slip_deg == 4)
    bk = calibrate_bk(_mean(per_run[reference], "sliding_start_m"),
                      _mean(per_run[reference], "contact_length_m"),
                      float(np.radians(reference.slip_deg)),
                      wheel_vertical_force_n(pound_force_to_newtons(reference.weight_lb)),
                      tyre.mu_carpet)
    rows = []
    for run, results in per_run.items():
        fz = wheel_vertical_force_n(pound_force_to_newtons(run.weight_lb))
        two_a = _mean(results, "contact_length_m")
        x_s = _mean(results, "sliding_start_m")
        alpha = _mean(results, "alpha_v_per_m")
        slip = slip_map.slip_deg(alpha)
        sliding = 2 * sum(r.whole_patch_sliding for r in results) > len(results)
        true_two_a = tyre.contact_length_m[run.weight_lb]
        theta = sliding_parameter_theta(true_two_a, tyre.bk_n_per_m2, tyre.mu(run.surface), fz)
        rows.append(ReproducedRun(
            run=run, fz_n=fz,
            true_sliding_start_m=_true_sliding_start(true_two_a, float(np.radians(run.slip_deg)),
                                                     theta, tyre.pressure_skew),
            alpha_v_per_m=alpha, beta=_mean(results, "beta"), sliding_start_m=x_s,
            contact_length_m=two_a, slip_estimate_deg=slip,
            mu_estimated_slip=(float("nan") if sliding
                               else estimate_mu(x_s, two_a, float(np.radians(slip)), fz, bk)),
            mu_actual_slip=(float("nan") if sliding
                            else estimate_mu(x_s, two_a, float(np.radians(run.slip_deg)), fz,
                                             bk)),
            true_mu=tyre.mu(run.surface), whole_patch_sliding=sliding, patches=len(results)))
    return Table82Reproduction(rows=rows, slip_map=slip_map, bk_n_per_m2=bk, tyre=tyre)

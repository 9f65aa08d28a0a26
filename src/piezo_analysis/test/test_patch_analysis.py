"""End-to-end analysis of synthetic beam-model traces (chapter 7 chain)."""

import numpy as np
import pytest

from piezo_analysis.friction_estimation import calibrate_bk, estimate_mu
from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchStatus,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.synthetic_trace import PatchSpec, synthetic_trace
from piezo_analysis.tire_models import beam_deflection, sliding_parameter_theta, sliding_start

TWO_A = 0.09
FZ_N = 174.75
BK = 200000.0


def beam_trace(slip_deg: float, mu: float, rng: np.random.Generator):
    lateral = None
    x_s = float("nan")
    if slip_deg:
        slip = np.radians(slip_deg)
        x_s = sliding_start(TWO_A, sliding_parameter_theta(TWO_A, BK, mu, FZ_N), slip)

        def lateral(x):
            return beam_deflection(x, TWO_A, slip, x_s)

    trace = synthetic_trace(PatchSpec(TWO_A, FZ_N, lateral), noise_v=0.002, bias_v=0.01,
                            rng=rng)
    return trace, x_s


@pytest.fixture(scope="module")
def analysed():
    rng = np.random.default_rng(5)
    reference, _ = beam_trace(0.0, 1.0, rng)
    params = AnalysisParams(zero_slip=fit_reference_profile(reference.time_s,
                                                            reference.voltage_v), fz_n=FZ_N)
    out = {}
    for key in ((4.0, 1.0), (4.0, 0.6)):
        trace, x_s = beam_trace(*key, rng)
        out[key] = (analyze_trace(trace.time_s, trace.voltage_v, params), x_s, trace)
    return params, out


def test_one_ok_result_per_revolution_with_the_true_interval(analysed):
    _, out = analysed
    results, _, trace = out[(4.0, 1.0)]
    assert [r.status for r in results] == [PatchStatus.OK] * 4
    for r, entry in zip(results, trace.entry_times_s, strict=True):
        assert r.start_s == pytest.approx(entry, abs=1.5e-3)
        assert r.contact_length_m == pytest.approx(TWO_A, abs=1e-3)
        assert r.curves is not None and r.curves.x_m.size == 241


def test_sliding_start_recovered_for_beam_model_tyre(analysed):
    _, out = analysed
    for results, x_s, _ in out.values():
        for r in results:
            assert r.sliding_start_m == pytest.approx(x_s, abs=3e-3)
            assert not r.whole_patch_sliding
            assert r.slip_angle_rad == pytest.approx(np.radians(r.slip_angle_deg))
            assert r.fit_residual_v < 0.02 * np.max(np.abs(r.curves.developed_v))


def test_mu_recovered_after_bk_calibration_on_the_mu_one_run(analysed):
    _, out = analysed
    reference = out[(4.0, 1.0)][0]
    bk = calibrate_bk(np.mean([r.sliding_start_m for r in reference]),
                      np.mean([r.contact_length_m for r in reference]), np.radians(4.0), FZ_N)
    assert bk == pytest.approx(BK, rel=0.05)
    # mu with the calibrated bk and the true slip, which isolates the x_s estimate.
    for r in out[(4.0, 0.6)][0]:
        mu = estimate_mu(r.sliding_start_m, r.contact_length_m, np.radians(4.0), FZ_N, bk)
        assert mu == pytest.approx(0.6, rel=0.15)


def test_mu_in_results_uses_bk_and_the_slip_map(analysed):
    params, out = analysed
    results, _, trace = out[(4.0, 0.6)]
    with_bk = AnalysisParams(zero_slip=params.zero_slip, fz_n=FZ_N, bk_n_per_m2=BK)
    for r in analyze_trace(trace.time_s, trace.voltage_v, with_bk):
        assert r.status is PatchStatus.OK and np.isfinite(r.mu)
        assert r.slip_angle_deg == pytest.approx(0.14 * abs(r.alpha_v_per_m) - 4.0)
    assert all(np.isnan(r.mu) for r in results)
    assert all("no bk" in r.message for r in results)

"""Noisy, truncated, flat and malformed traces give a status, never an exception."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchStatus,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.piezo_circuit import PiezoCircuit
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import beam_deflection

FZ_N = 174.75


@pytest.fixture(scope="module")
def params():
    ref = synthetic_trace(PatchSpec(0.09, FZ_N), noise_v=0.001,
                          rng=np.random.default_rng(1))
    return AnalysisParams(zero_slip=fit_reference_profile(ref.time_s, ref.voltage_v),
                          fz_n=FZ_N, bk_n_per_m2=2e5)


@pytest.fixture(scope="module")
def slip_trace():
    def lateral(x):
        return beam_deflection(x, 0.09, np.radians(4.0), 0.065)
    return synthetic_trace(PatchSpec(0.09, FZ_N, lateral), TraceTiming(revolutions=2),
                           noise_v=0.001, rng=np.random.default_rng(2))


def single(results):
    assert len(results) == 1
    return results[0]


def test_flat_trace(params):
    t = np.arange(5000) * 1e-3
    r = single(analyze_trace(t, np.full(t.size, 0.3), params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH and "flat" in r.message
    assert np.isnan(r.slip_angle_deg) and np.isnan(r.mu) and r.curves is None


def test_pure_noise_trace(params):
    t = np.arange(20000) * 1e-3
    v = np.random.default_rng(3).normal(0.0, 0.05, t.size)
    r = single(analyze_trace(t, v, params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH


def test_signal_buried_in_noise(params, slip_trace):
    noise = np.random.default_rng(4).normal(0.0, 0.2, slip_trace.time_s.size)
    noisy = slip_trace.voltage_v + noise
    r = single(analyze_trace(slip_trace.time_s, noisy, params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH and "noise" in r.message


def test_truncated_inside_the_only_patch(params, slip_trace):
    end = int((slip_trace.entry_times_s[0] + 0.12) / 1e-3)
    r = single(analyze_trace(slip_trace.time_s[:end], slip_trace.voltage_v[:end], params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH


def test_too_short_and_empty_traces(params):
    for n in (0, 1, 7):
        r = single(analyze_trace(np.arange(n) * 1e-3, np.zeros(n), params))
        assert r.status is PatchStatus.NO_CONTACT_PATCH and "too few" in r.message


def test_non_increasing_time(params, slip_trace):
    t = slip_trace.time_s.copy()
    t[100] = t[99]
    r = single(analyze_trace(t, slip_trace.voltage_v, params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH and "increasing" in r.message


def test_nan_inside_a_patch_fails_only_that_patch(params, slip_trace):
    v = slip_trace.voltage_v.copy()
    v[int((slip_trace.entry_times_s[1] + 0.1) / 1e-3)] = np.nan
    results = analyze_trace(slip_trace.time_s, v, params)
    assert [r.status for r in results] == [PatchStatus.OK, PatchStatus.FIT_FAILED]
    assert "non-finite" in results[1].message
    assert np.isfinite(results[0].slip_angle_deg)


def test_all_nan_trace(params):
    t = np.arange(3000) * 1e-3
    r = single(analyze_trace(t, np.full(t.size, np.nan), params))
    assert r.status is PatchStatus.NO_CONTACT_PATCH


def test_patch_that_the_model_cannot_fit_is_reported_as_failed(params):
    # A patch whose developed voltage wiggles five times cannot be f(x) + g(x).
    t = np.arange(3000) * 1e-3
    u = (t - 0.4) / 0.24
    wiggly = np.where((u >= 0) & (u <= 1),
                      -20 * np.sin(np.pi * u) * (1 + 0.9 * np.sin(2 * np.pi * 5 * u)), 0.0)
    measured = PiezoCircuit().measured_from_developed(wiggly, 1000.0)
    results = analyze_trace(t, measured, params)
    assert results
    for r in results:
        assert r.status is PatchStatus.FIT_FAILED and "residual" in r.message
        assert np.isnan(r.slip_angle_deg) and np.isfinite(r.start_s)
        assert r.fit_residual_v > 0.05 * 16.0


@given(values=st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32),
                       min_size=0, max_size=400))
@settings(max_examples=60, deadline=None)
def test_arbitrary_samples_never_raise(params, values):
    v = np.array(values, dtype=float)
    results = analyze_trace(np.arange(v.size) * 1e-3, v, params)
    assert results and all(isinstance(r.status, PatchStatus) for r in results)

"""Rolling analysis of a batched stream: the same results as analyze_trace, each once."""

from dataclasses import fields
from itertools import pairwise

import numpy as np
import pytest

from piezo_analysis.errors import ConfigurationError
from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchResult,
    PatchStatus,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import beam_deflection
from piezo_analysis.voltage_stream import StreamAnalyzer, split_into_batches


def scalars(result: PatchResult) -> list[float]:
    return [getattr(result, f.name) for f in fields(result)
            if f.name not in ("status", "message", "curves")]


@pytest.fixture(scope="module")
def setup():
    rng = np.random.default_rng(21)
    zero = synthetic_trace(PatchSpec(0.09, 174.75), noise_v=0.002, bias_v=0.01, rng=rng)
    params = AnalysisParams(zero_slip=fit_reference_profile(zero.time_s, zero.voltage_v),
                            fz_n=174.75)

    def lateral(x):
        return beam_deflection(x, 0.09, np.radians(6.0), 0.06)

    run = synthetic_trace(PatchSpec(0.09, 174.75, lateral), TraceTiming(revolutions=5),
                          noise_v=0.002, bias_v=0.01, rng=rng)
    return params, run


@pytest.mark.parametrize(("batch", "interval_s"), [(1, 0.05), (37, 0.3), (250, 1.0)])
def test_any_batching_gives_analyze_trace(setup, batch, interval_s):
    params, run = setup
    batches = split_into_batches(run.time_s, run.voltage_v, 1000.0, batch)
    stream = StreamAnalyzer(params, 3.5, interval_s)
    results = [r for b in batches for r in stream.add_batch(b)]
    expected = analyze_trace(np.concatenate([b.time_s for b in batches]),
                             np.concatenate([b.voltage_v for b in batches]), params)
    assert len(expected) == 5 and len(results) == 5
    for got, want in zip(results, expected, strict=True):
        assert got.status is want.status and got.message == want.message
        np.testing.assert_array_equal(scalars(got), scalars(want))  # NaN equals NaN here
        np.testing.assert_array_equal(got.curves.fitted_v, want.curves.fitted_v)
    assert stream.gaps == 0 and stream.samples == run.time_s.size


def test_quiet_stream_reports_no_contact_patch_once_per_window(setup):
    params, _ = setup
    t = np.arange(12000) / 1000.0
    noise = np.random.default_rng(0).normal(0.0, 0.002, t.size)
    stream = StreamAnalyzer(params, 3.0, 0.5)
    results = [r for b in split_into_batches(t, noise, 1000.0) for r in stream.add_batch(b)]
    assert [r.status for r in results] == [PatchStatus.NO_CONTACT_PATCH] * 3
    for earlier, later in pairwise(results):
        assert later.start_s > earlier.end_s
        assert later.end_s - later.start_s == pytest.approx(3.0, abs=2e-3)


def test_buffer_must_hold_the_longest_patch_and_an_interval(setup):
    with pytest.raises(ConfigurationError, match="must exceed the longest patch"):
        StreamAnalyzer(setup[0], 2.4, 0.5)

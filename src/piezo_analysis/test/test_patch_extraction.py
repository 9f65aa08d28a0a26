"""Contact-patch interval (sections 7.1-7.1.1) on synthetic traces."""

import numpy as np
import pytest

from piezo_analysis.errors import TraceFormatError
from piezo_analysis.patch_extraction import (
    ExtractionParams,
    filtered_derivative,
    find_contact_patches,
)
from piezo_analysis.synthetic_trace import PatchSpec, SensorModel, TraceTiming, synthetic_trace

FZ_N = 174.75
SAMPLE_S = 1e-3


def make_trace(noise_v: float, seed: int = 0, sensor: SensorModel | None = None,
               revolutions: int = 5):
    spec = PatchSpec(0.09, FZ_N, None, sensor or SensorModel())
    return synthetic_trace(spec, TraceTiming(revolutions=revolutions), noise_v=noise_v,
                           bias_v=0.02, rng=np.random.default_rng(seed))


@pytest.mark.parametrize(("noise_v", "tolerance_samples"), [(0.0, 0), (0.002, 1)])
def test_patches_found_at_the_true_entry_and_exit(noise_v, tolerance_samples):
    trace = make_trace(noise_v)
    search = find_contact_patches(trace.time_s, trace.voltage_v)
    assert len(search.intervals) == 5
    for interval, entry in zip(search.intervals, trace.entry_times_s, strict=True):
        assert abs(interval.start_s - entry) <= tolerance_samples * SAMPLE_S + 1e-9
        assert abs(interval.end_s - (entry + trace.patch_duration_s)) <= (
            tolerance_samples * SAMPLE_S + 1e-9)
        assert interval.duration_s == pytest.approx(0.24, abs=2 * SAMPLE_S)


def test_polarity_does_not_matter():
    trace = make_trace(0.001, sensor=SensorModel(vertical_gain_v_per_pa=3e-4))
    search = find_contact_patches(trace.time_s, trace.voltage_v)
    assert [round(i.start_s, 3) for i in search.intervals] == pytest.approx(
        list(trace.entry_times_s), abs=1e-3)


def test_coarse_search_without_refinement_is_within_a_few_samples():
    trace = make_trace(0.002, seed=3)
    search = find_contact_patches(trace.time_s, trace.voltage_v,
                                  ExtractionParams(refine_window=0))
    assert len(search.intervals) == 5
    for interval, entry in zip(search.intervals, trace.entry_times_s, strict=True):
        assert abs(interval.start_s - entry) <= 3 * SAMPLE_S + 1e-9


def test_truncated_patches_at_both_ends_are_dropped():
    trace = make_trace(0.001, revolutions=3)
    t, v = trace.time_s, trace.voltage_v
    # Cut inside the first patch and inside the last one.
    first_mid = int((trace.entry_times_s[0] + 0.1) / SAMPLE_S)
    last_mid = int((trace.entry_times_s[-1] + 0.1) / SAMPLE_S)
    search = find_contact_patches(t[first_mid:last_mid], v[first_mid:last_mid])
    assert len(search.intervals) == 1
    assert search.intervals[0].start_s == pytest.approx(trace.entry_times_s[1], abs=1e-3)


def test_median_filter_removes_isolated_spikes_from_the_derivative():
    t = np.arange(200) * SAMPLE_S
    v = np.zeros(200)
    v[100] = 5.0
    assert np.all(filtered_derivative(t, v, 5) == 0.0)
    assert np.max(np.abs(filtered_derivative(t, v, 1))) == pytest.approx(5.0 / SAMPLE_S)


def test_invalid_inputs_raise_clear_errors():
    with pytest.raises(ValueError, match="odd"):
        ExtractionParams(median_order=4)
    with pytest.raises(TraceFormatError):
        find_contact_patches(np.arange(10.0), np.arange(9.0))

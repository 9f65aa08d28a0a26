"""Time per contact patch of the full analysis chain (extraction to mu).

Usage: python bench/patch_speed.py [revolutions]   (run from the package root)
"""

import sys
import time

import numpy as np

from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchStatus,
    analyze_patch,
    analyze_trace,
    developed_patches,
    fit_reference_profile,
)
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import parabolic_brush_deflection, sliding_parameter_theta

FZ_N = 174.75
TWO_A = 0.09


def main(revolutions: int = 50) -> None:
    rng = np.random.default_rng(0)
    timing = TraceTiming(revolutions=revolutions)
    reference = synthetic_trace(PatchSpec(TWO_A, FZ_N), timing, noise_v=0.002, rng=rng)
    params = AnalysisParams(
        zero_slip=fit_reference_profile(reference.time_s, reference.voltage_v), fz_n=FZ_N,
        bk_n_per_m2=2.3e5)
    theta = sliding_parameter_theta(TWO_A, 2.3e5, 1.0, FZ_N)
    for slip_deg in (4.0, 12.0):
        def lateral(x: np.ndarray, slip: float = float(np.radians(slip_deg))) -> np.ndarray:
            return parabolic_brush_deflection(x, TWO_A, slip, theta, 0.3)

        trace = synthetic_trace(PatchSpec(TWO_A, FZ_N, lateral), timing, noise_v=0.002,
                                rng=rng)
        start = time.perf_counter()
        results = analyze_trace(trace.time_s, trace.voltage_v, params)
        whole = (time.perf_counter() - start) / len(results)
        patches, _ = developed_patches(trace.time_s, trace.voltage_v, params.signal)
        fits = []
        for patch in patches:
            start = time.perf_counter()
            analyze_patch(patch, params)
            fits.append(time.perf_counter() - start)
        ok = sum(r.status is PatchStatus.OK for r in results)
        print(f"slip {slip_deg:4.1f} deg: {len(results)} patches ({ok} ok), "
              f"{1e3 * whole:.1f} ms per patch for the whole chain, fit alone "
              f"median {1e3 * np.median(fits):.1f} ms, max {1e3 * np.max(fits):.1f} ms")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 50)

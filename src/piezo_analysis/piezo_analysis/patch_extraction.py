"""Contact-patch intervals of a piezo trace (report sections 7.1 and 7.1.1).

The measured voltage is differentiated (which removes its bias), the derivative is passed
through a median filter of order 5, and the patch runs between the zero-derivative points
around the derivative peaks: the entry edge is a peak of one sign, the exit edge a peak of
the other sign. With the forward difference d_i = (V_{i+1} - V_i) / dt the patch runs from
sample i + 1 after the last zero d_i before the entry peak (the first sample that moved)
to sample j of the first zero d_j after the exit peak (the last sample that moved).

"Zero" means |dV/dt| at most zero_factor robust noise deviations (1.4826 x the median
absolute deviation of the filtered derivative) and at least zero_fraction of the largest
edge, so that the slow recovery of the high-pass circuit between patches counts as flat.
Edges must exceed both edge_fraction of the largest |dV/dt| and noise_factor noise
deviations. The polarity (whether the patch pulse is positive or negative) is that of the
sample farthest from the median voltage.

Refinement (refine_window > 0): noise shifts those zero points by a few samples, and one
sample of misalignment moves f(x) by about 1 % of its peak. Each end is therefore moved to
the corner of the voltage within +-refine_window samples: the break of the continuous
two-segment line that fits the samples best (a flat approach, then the steep edge).

Non-finite voltage samples get a zero derivative for the search; the analysis rejects any
patch that contains one.
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import find_peaks, medfilt

from piezo_analysis.errors import TraceFormatError

_MAD_TO_SIGMA = 1.4826


@dataclass(frozen=True)
class ExtractionParams:
    """Tuning of the patch search; median_order = 5 is the report's choice (section 7.1.1)."""

    median_order: int = 5
    edge_fraction: float = 0.3
    noise_factor: float = 8.0
    zero_factor: float = 3.0
    zero_fraction: float = 0.02
    min_duration_s: float = 0.02
    max_duration_s: float = 2.0
    refine_window: int = 12

    def __post_init__(self) -> None:
        if self.median_order < 1 or self.median_order % 2 == 0:
            raise ValueError(f"median_order must be a positive odd number: {self.median_order}")


@dataclass(frozen=True)
class PatchInterval:
    """Samples [start_index, end_index] (inclusive) of one contact patch."""

    start_index: int
    end_index: int
    start_s: float
    end_s: float

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


@dataclass(frozen=True)
class PatchSearch:
    """Patches found in a trace, and why none were when the tuple is empty."""

    intervals: tuple[PatchInterval, ...]
    message: str


def validate_trace(time_s: ArrayLike,
                   voltage_v: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return both arrays as float vectors; raise TraceFormatError on a layout mismatch."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(voltage_v, dtype=float)
    if t.ndim != 1 or v.shape != t.shape:
        raise TraceFormatError(f"time {t.shape} and voltage {v.shape} must be equal 1-D arrays")
    return t, v


def filtered_derivative(time_s: ArrayLike, voltage_v: ArrayLike,
                        median_order: int = 5) -> NDArray[np.float64]:
    """Forward difference dV/dt (sample i to i + 1) through a median filter (section 7.1.1).

    Returns n - 1 values; non-finite differences are set to zero before filtering.
    """
    t, v = validate_trace(time_s, voltage_v)
    d = np.diff(v) / np.diff(t)
    d[~np.isfinite(d)] = 0.0
    return medfilt(d, median_order) if d.size >= median_order else d


def _patch_polarity(v: NDArray[np.float64]) -> float:
    finite = v[np.isfinite(v)]
    deviation = finite - np.median(finite)
    return 1.0 if deviation[np.argmax(np.abs(deviation))] >= 0.0 else -1.0


def _edges(d: NDArray[np.float64], height: float, distance: int) -> list[tuple[int, int]]:
    rising, _ = find_peaks(d, height=height, distance=distance)
    falling, _ = find_peaks(-d, height=height, distance=distance)
    return sorted([(int(i), 1) for i in rising] + [(int(i), -1) for i in falling])


def _pair_edges(edges: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """(entry peak, exit peak): first rising edge, then the last falling edge before the next
    rising edge that follows a falling one."""
    pairs: list[tuple[int, int]] = []
    entry: int | None = None
    exit_peak: int | None = None
    for index, sign in edges:
        if sign > 0:
            if entry is not None and exit_peak is not None:
                pairs.append((entry, exit_peak))
                entry, exit_peak = None, None
            if entry is None:
                entry = index
        elif entry is not None:
            exit_peak = index
    if entry is not None and exit_peak is not None:
        pairs.append((entry, exit_peak))
    return pairs


def _corner_index(v: NDArray[np.float64], centre: int, window: int) -> int:
    """Break of the best continuous two-segment line through v[centre - window: + window]."""
    lo, hi = max(centre - window, 0), min(centre + window, v.size - 1)
    segment = v[lo: hi + 1]
    if window == 0 or hi - lo < 6 or not np.all(np.isfinite(segment)):
        return centre
    index = np.arange(lo, hi + 1, dtype=float)
    best, best_sse = centre, np.inf
    for k in range(lo + 2, hi - 1):
        design = np.column_stack([np.ones_like(index), np.minimum(index - k, 0.0),
                                  np.maximum(index - k, 0.0)])
        coefficients = np.linalg.lstsq(design, segment, rcond=None)[0]
        sse = float(np.sum((design @ coefficients - segment) ** 2))
        if sse < best_sse:
            best, best_sse = k, sse
    return best


def find_contact_patches(time_s: ArrayLike, voltage_v: ArrayLike,
                         params: ExtractionParams | None = None) -> PatchSearch:
    """Contact patches of a trace (sections 7.1-7.1.1); never raises on the trace content.

    Patches whose zero-derivative point would lie beyond either end of the trace
    (truncated patches) and patches outside [min_duration_s, max_duration_s] are dropped.
    """
    p = params or ExtractionParams()
    t, v = validate_trace(time_s, voltage_v)
    if t.size < 3 * p.median_order or np.count_nonzero(np.isfinite(v)) < 3 * p.median_order:
        return PatchSearch((), f"trace has too few finite samples ({t.size})")
    if not np.all(np.diff(t) > 0.0):
        return PatchSearch((), "time stamps are not strictly increasing")
    d = filtered_derivative(t, v, p.median_order) * _patch_polarity(v)
    largest = float(np.max(np.abs(d)))
    noise = _MAD_TO_SIGMA * float(np.median(np.abs(d - np.median(d))))
    if largest == 0.0:
        return PatchSearch((), "trace is flat: its derivative is zero everywhere")
    if largest < p.noise_factor * noise:
        return PatchSearch((), f"no derivative edge rises above {p.noise_factor:g} x the noise "
                               f"(largest {largest:.3g} V/s, noise {noise:.3g} V/s)")
    height = max(p.edge_fraction * largest, p.noise_factor * noise)
    zero = max(p.zero_factor * noise, p.zero_fraction * largest)
    min_samples = max(int(p.min_duration_s / float(np.median(np.diff(t)))), 1)
    intervals: list[PatchInterval] = []
    dropped: list[str] = []
    for entry, exit_peak in _pair_edges(_edges(d, height, min_samples)):
        flat_before = np.flatnonzero(d[: entry + 1] <= zero)
        flat_after = np.flatnonzero(d[exit_peak:] >= -zero)
        if flat_before.size == 0 or flat_after.size == 0:
            dropped.append(f"truncated patch near t = {t[entry]:.3f} s")
            continue
        start = _corner_index(v, int(flat_before[-1]) + 1, p.refine_window)
        end = _corner_index(v, exit_peak + int(flat_after[0]), p.refine_window)
        duration = t[end] - t[start]
        if not p.min_duration_s <= duration <= p.max_duration_s:
            dropped.append(f"patch of {duration:.3f} s at t = {t[start]:.3f} s is outside "
                           f"[{p.min_duration_s:g}, {p.max_duration_s:g}] s")
            continue
        intervals.append(PatchInterval(start, end, float(t[start]), float(t[end])))
    if intervals:
        return PatchSearch(tuple(intervals), "; ".join(dropped))
    reason = "; ".join(dropped) if dropped else "no entry edge followed by an exit edge"
    return PatchSearch((), f"no complete contact patch: {reason}")

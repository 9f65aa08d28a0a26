"""Batched piezo voltage streams and their rolling analysis, one result per contact patch.

A stream arrives as PiezoVoltage batches: a header stamp (time of the first sample), the
sequence number of the first sample, the sample rate and the voltages; sample i of a batch
was taken at stamp + i / sample_rate. StreamAnalyzer keeps the last buffer_s of samples and
runs the chapter 7 chain (patch_analysis) on that window whenever analysis_interval_s of
new samples has arrived, returning each contact patch once.
"""

from dataclasses import dataclass, field
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezo_analysis.errors import ConfigurationError, TraceFormatError
from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchResult,
    PatchStatus,
    analyze_patch,
    developed_patches,
)
from piezo_analysis.patch_extraction import validate_trace


@dataclass(frozen=True)
class VoltageBatch:
    """The samples of one PiezoVoltage message."""

    stamp_ns: int
    """Header stamp: acquisition time of the first sample [ns]."""
    first_sequence: int
    sample_rate_hz: float
    voltage_v: NDArray[np.float64] = field(repr=False)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.sample_rate_hz) and self.sample_rate_hz > 0.0):
            raise TraceFormatError(f"sample rate must be positive: {self.sample_rate_hz} Hz")
        if self.first_sequence < 0:
            raise TraceFormatError(f"negative first sequence number {self.first_sequence}")

    @property
    def time_s(self) -> NDArray[np.float64]:
        """Sample times [s]: header stamp + i / sample_rate."""
        return self.stamp_ns * 1e-9 + np.arange(self.voltage_v.size) / self.sample_rate_hz


def split_into_batches(time_s: ArrayLike, voltage_v: ArrayLike,
                       sample_rate_hz: float | None = None,
                       batch: int = 100) -> list[VoltageBatch]:
    """Cut a uniformly sampled trace into batches of `batch` samples (sequence from 0).

    The rate defaults to (n - 1) / (t_last - t_first). Each batch is stamped with the
    time of its first sample, rounded to the nanosecond. Raises TraceFormatError when
    the samples are not uniformly spaced (0.1 % of a period) or batch < 1.
    """
    t, v = validate_trace(time_s, voltage_v)
    if batch < 1:
        raise TraceFormatError(f"batch must hold at least one sample: {batch}")
    if t.size == 0:
        return []
    if sample_rate_hz is None:
        span = t[-1] - t[0]
        sample_rate_hz = (t.size - 1) / span if span > 0.0 else float("nan")
    if t.size > 1 and not np.all(np.abs(np.diff(t) * sample_rate_hz - 1.0) <= 1e-3):
        raise TraceFormatError(f"time stamps are not uniformly sampled at {sample_rate_hz} Hz")
    return [VoltageBatch(stamp_ns=round(float(t[i]) * 1e9), first_sequence=i,
                         sample_rate_hz=float(sample_rate_hz), voltage_v=v[i: i + batch])
            for i in range(0, t.size, batch)]


class StreamAnalyzer:
    """Rolling analysis of a batched voltage stream (report chapter 7, per contact patch).

    Continuity: a batch whose first sequence number is not the one after the previous
    batch, or whose first stamp is not later than the last sample, restarts the buffer
    and counts as a gap. A patch is analysed (analyze_patch, exactly as analyze_trace
    does) once refine_window + median_order + 1 samples lie on both sides of it in the
    window, so that the result does not depend on where the window was cut; it is
    returned once (every patch starting before the end of the last returned one is
    skipped). When a full window holds no patch at all and overlaps neither a returned
    patch nor an earlier such window, one NO_CONTACT_PATCH result is returned, with
    start_s/end_s = the window searched.
    """

    def __init__(self, params: AnalysisParams, buffer_s: float,
                 analysis_interval_s: float) -> None:
        longest = params.signal.extraction.max_duration_s
        if not analysis_interval_s > 0.0 or not buffer_s > longest + analysis_interval_s:
            raise ConfigurationError(
                f"buffer_s = {buffer_s} s must exceed the longest patch ({longest} s) plus "
                f"analysis_interval_s = {analysis_interval_s} s (> 0)")
        self.params = params
        self.buffer_s = buffer_s
        self.analysis_interval_s = analysis_interval_s
        self.gaps = 0
        self.samples = 0
        self._next_sequence: int | None = None
        self._restart()

    def _restart(self) -> None:
        self._time = np.empty(0)
        self._voltage = np.empty(0)
        self._full = False
        self._analysed_until_s = -math.inf
        self._reported_until_s = -math.inf
        self._quiet_until_s = -math.inf

    @property
    def duration_s(self) -> float:
        """Time span of the samples in the buffer."""
        return float(self._time[-1] - self._time[0]) if self._time.size else 0.0

    def add_batch(self, batch: VoltageBatch) -> list[PatchResult]:
        """Append one batch; returns the results of patches not returned before."""
        time_s = batch.time_s
        if time_s.size == 0:
            return []
        if self._next_sequence is not None and (
                batch.first_sequence != self._next_sequence or time_s[0] <= self._time[-1]):
            self.gaps += 1
            self._restart()
        self._next_sequence = batch.first_sequence + time_s.size
        self.samples += time_s.size
        if self._time.size == 0:
            self._analysed_until_s = float(time_s[0])
        self._time = np.concatenate([self._time, time_s])
        self._voltage = np.concatenate([self._voltage, batch.voltage_v])
        first = int(np.searchsorted(self._time, self._time[-1] - self.buffer_s))
        if first > 0:
            self._full = True
            self._time, self._voltage = self._time[first:], self._voltage[first:]
        if self._time[-1] - self._analysed_until_s < self.analysis_interval_s:
            return []
        self._analysed_until_s = float(self._time[-1])
        return self._new_results()

    def _new_results(self) -> list[PatchResult]:
        t, v = self._time, self._voltage
        patches, message = developed_patches(t, v, self.params.signal)
        extraction = self.params.signal.extraction
        margin = extraction.refine_window + extraction.median_order + 1
        results = []
        for patch in patches:
            interval = patch.interval
            if interval.start_s <= self._reported_until_s or interval.start_index < margin:
                continue
            if interval.end_index + margin >= t.size:
                break
            results.append(analyze_patch(patch, self.params))
            self._reported_until_s = interval.end_s
        if not patches and self._full and t[0] > max(self._reported_until_s,
                                                       self._quiet_until_s):
            results.append(PatchResult(status=PatchStatus.NO_CONTACT_PATCH, message=message,
                                       start_s=float(t[0]), end_s=float(t[-1])))
            self._quiet_until_s = float(t[-1])
        return results

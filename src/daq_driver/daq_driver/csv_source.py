"""Stream a recorded DAQ CSV as numbered batches with per-sample quality flags.

Required columns: ``time_s, lateral_force_n, lateral_accel_mps2, vertical_accel_mps2,
speed_mps`` (any order; extra columns such as ``mu_true`` are ignored). Every data row
becomes one sample, good or bad: unparsable or empty fields become NaN and are flagged
NON_FINITE, values at the configured physical limits are flagged SATURATED, and missing
time steps at the nominal rate (report: 400 Hz, §2.1) are counted and the sample after a
gap is flagged DROPOUT_BEFORE. Nothing is dropped or interpolated.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
import csv
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType, TracebackType
from typing import TextIO

import numpy as np

from daq_driver.errors import CsvSourceError
from daq_driver.sample_flags import FLAG_DTYPE, SampleFlag, flag_batch
from snowplow_runtime.units import STANDARD_GRAVITY_MPS2

REQUIRED_COLUMNS = (
    "time_s",
    "lateral_force_n",
    "lateral_accel_mps2",
    "vertical_accel_mps2",
    "speed_mps",
)

# Sensor ranges: 1000 lbf pancake load cell, +-50 g MEMS accelerometer axes.
DEFAULT_LIMITS: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "lateral_force_n": (-4448.0, 4448.0),
        "lateral_accel_mps2": (-50 * STANDARD_GRAVITY_MPS2, 50 * STANDARD_GRAVITY_MPS2),
        "vertical_accel_mps2": (-50 * STANDARD_GRAVITY_MPS2, 50 * STANDARD_GRAVITY_MPS2),
    }
)


@dataclass(frozen=True)
class CsvBatch:
    """Consecutive samples of a recording; ``seq`` counts batches from 0 and
    ``first_sample`` is the row number (from 0) of the first sample."""

    seq: int
    first_sample: int
    time_s: np.ndarray
    lateral_force_n: np.ndarray
    lateral_accel_mps2: np.ndarray
    vertical_accel_mps2: np.ndarray
    speed_mps: np.ndarray
    flags: np.ndarray
    dropped_samples: int

    def __len__(self) -> int:
        return len(self.time_s)


@dataclass
class CsvStats:
    """Running totals over the batches read so far."""

    samples: int = 0
    dropped_samples: int = 0
    non_finite_samples: int = 0
    saturated_samples: int = 0
    time_errors: int = 0


def _parse(field: str) -> float:
    try:
        return float(field)
    except ValueError:
        return float("nan")


class CsvSource:
    """Iterator over :class:`CsvBatch` es of ``batch_size`` samples (the last may be shorter).

    The header is checked on construction; use as a context manager or call ``close``.
    """

    def __init__(
        self,
        path: str | Path,
        batch_size: int = 400,
        sample_rate_hz: float = 400.0,
        limits: Mapping[str, tuple[float, float]] | None = DEFAULT_LIMITS,
    ) -> None:
        if batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        self.path = Path(path)
        self.batch_size = batch_size
        self.sample_rate_hz = sample_rate_hz
        self.limits = limits
        self.stats = CsvStats()
        try:
            self._file: TextIO = open(self.path, newline="", encoding="utf-8")
        except OSError as exc:
            raise CsvSourceError(f"{self.path}: cannot open ({exc.strerror})") from exc
        self._reader = csv.reader(self._file)
        header = [h.strip() for h in next(self._reader, [])]
        missing = [c for c in REQUIRED_COLUMNS if c not in header]
        if missing:
            self._file.close()
            raise CsvSourceError(
                f"{self.path}: missing required column(s) {missing}; header is {header}"
            )
        self._columns = [header.index(c) for c in REQUIRED_COLUMNS]
        self._seq = 0
        self._last_time: float | None = None  # latest (largest) timestamp so far
        self._rows_since_last_time = 0  # rows read after the row that carried it

    def __enter__(self) -> CsvSource:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        self._file.close()

    def __iter__(self) -> Iterator[CsvBatch]:
        while True:
            batch = self.read_batch()
            if batch is None:
                return
            yield batch

    def _read_rows(self) -> np.ndarray:
        rows: list[list[float]] = []
        width = max(self._columns) + 1
        for row in self._reader:
            if not row or not any(field.strip() for field in row):
                continue  # blank line: not a sample
            row = row + [""] * (width - len(row))
            rows.append([_parse(row[i]) for i in self._columns])
            if len(rows) == self.batch_size:
                break
        return np.array(rows, dtype=float).reshape(-1, len(REQUIRED_COLUMNS))

    def _time_flags(self, t: np.ndarray) -> tuple[np.ndarray, int]:
        """DROPOUT_BEFORE / TIME_NOT_INCREASING against the latest timestamp seen so far
        (carried across batches); rows with a NaN time count as samples but set no time."""
        n = len(t)
        # element 0 stands for the latest timestamp of earlier batches, at its row offset
        ext_time = np.concatenate((
            [-np.inf if self._last_time is None else self._last_time],
            np.where(np.isfinite(t), t, -np.inf),
        ))
        ext_row = np.concatenate(([-1 - self._rows_since_last_time], np.arange(n)))
        running_max = np.maximum.accumulate(ext_time)
        new_max = ext_time > np.concatenate(([-np.inf], running_max[:-1]))
        max_row = np.maximum.accumulate(np.where(new_max, ext_row, np.iinfo(np.int64).min))
        previous, previous_row = running_max[:-1], max_row[:-1]  # before each sample
        check = np.isfinite(t) & np.isfinite(previous)
        dt = np.where(check, t - previous, 0.0)
        backwards = check & (dt <= 0)
        forward = check & ~backwards
        missing = np.zeros(n, dtype=np.int64)
        missing[forward] = (np.rint(dt[forward] * self.sample_rate_hz).astype(np.int64)
                            - (np.arange(n) - previous_row)[forward])
        gaps = forward & (missing >= 1)
        flags = np.zeros(n, dtype=FLAG_DTYPE)
        flags[gaps] |= FLAG_DTYPE(SampleFlag.DROPOUT_BEFORE)
        flags[backwards] |= FLAG_DTYPE(SampleFlag.TIME_NOT_INCREASING)
        if np.isfinite(running_max[-1]):
            self._last_time = float(running_max[-1])
            self._rows_since_last_time = int(n - 1 - max_row[-1])
        return flags, int(missing[gaps].sum())

    def read_batch(self) -> CsvBatch | None:
        """The next batch, or None at the end of the file."""
        values = self._read_rows()
        if len(values) == 0:
            return None
        channels = {name: values[:, j] for j, name in enumerate(REQUIRED_COLUMNS)}
        flags = flag_batch(channels, self.limits)
        time_flags, dropped = self._time_flags(channels["time_s"])
        flags |= time_flags
        batch = CsvBatch(
            seq=self._seq,
            first_sample=self.stats.samples,
            **channels,
            flags=flags,
            dropped_samples=dropped,
        )
        self._seq += 1
        s = self.stats
        s.samples += len(values)
        s.dropped_samples += dropped
        s.non_finite_samples += int(np.count_nonzero(flags & SampleFlag.NON_FINITE))
        s.saturated_samples += int(np.count_nonzero(flags & SampleFlag.SATURATED))
        s.time_errors += int(np.count_nonzero(flags & SampleFlag.TIME_NOT_INCREASING))
        return batch

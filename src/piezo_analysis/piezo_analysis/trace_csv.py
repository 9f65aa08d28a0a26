"""Piezo traces as CSV files.

Layout: lines starting with '#' are comments; the first other line is a header naming the
columns; columns `time_s` (seconds, strictly increasing) and `voltage_v` (measured voltage
V_L across the load resistor, volts) are required, in any order, and further columns are
ignored. Empty or `nan` voltage cells are read as NaN (missing samples).
"""

import csv
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezo_analysis.errors import TraceFormatError

TIME_COLUMN = "time_s"
VOLTAGE_COLUMN = "voltage_v"


def _number(cell: str, path: Path, line: int) -> float:
    text = cell.strip()
    if text == "":
        return float("nan")
    try:
        return float(text)
    except ValueError as error:
        raise TraceFormatError(f"{path}:{line}: {cell!r} is not a number") from error


def read_trace_csv(path: str | Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(time_s, voltage_v) arrays of a trace CSV; raises TraceFormatError on bad layout."""
    path = Path(path)
    with path.open(newline="") as handle:
        rows = [(n, row) for n, row in enumerate(csv.reader(handle), start=1)
                if row and not row[0].lstrip().startswith("#")]
    if not rows:
        raise TraceFormatError(f"{path}: no header line")
    header = [name.strip() for name in rows[0][1]]
    missing = [c for c in (TIME_COLUMN, VOLTAGE_COLUMN) if c not in header]
    if missing:
        raise TraceFormatError(f"{path}: missing column(s) {', '.join(missing)}")
    ti, vi = header.index(TIME_COLUMN), header.index(VOLTAGE_COLUMN)
    time_s, voltage_v = [], []
    for line, row in rows[1:]:
        if len(row) <= max(ti, vi):
            raise TraceFormatError(f"{path}:{line}: expected {len(header)} columns")
        time_s.append(_number(row[ti], path, line))
        voltage_v.append(_number(row[vi], path, line))
    return np.array(time_s, dtype=float), np.array(voltage_v, dtype=float)


def write_trace_csv(path: str | Path, time_s: ArrayLike, voltage_v: ArrayLike) -> None:
    """Write a trace in the layout read_trace_csv reads."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(voltage_v, dtype=float)
    if t.shape != v.shape or t.ndim != 1:
        raise TraceFormatError(f"time {t.shape} and voltage {v.shape} must be equal 1-D arrays")
    with Path(path).open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([TIME_COLUMN, VOLTAGE_COLUMN])
        writer.writerows((f"{a:.9g}", f"{b:.9g}") for a, b in zip(t, v, strict=True))

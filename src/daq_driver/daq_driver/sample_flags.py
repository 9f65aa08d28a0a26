"""Per-sample quality flags carried next to the DAQ channels.

Flagged samples keep the value that was read: a NaN stays NaN and a clipped reading stays
at the rail, so nothing is silently "repaired"; the flag tells a consumer why the value
is unusable (``UNUSABLE``) or what happened before it (``DROPOUT_BEFORE``).
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import IntFlag

import numpy as np

FLAG_DTYPE = np.uint16


class SampleFlag(IntFlag):
    """Bit flags of one sample (combine with ``|``); the values are friction_msgs' FLAG_*."""

    NONE = 0
    SATURATED = 1  # a channel is at or beyond its physical / ADC limit
    NON_FINITE = 2  # a channel is NaN or +-inf (missing field, bad conversion)
    DROPOUT_BEFORE = 4  # samples are missing between the previous sample and this one
    # 8 is friction_msgs FLAG_UNCOMPENSATED, set downstream by the steering compensation
    TIME_NOT_INCREASING = 16  # timestamp equal to or earlier than the previous one
    SPEED_STALE = 32  # the selected speed source was stale or missing; the speed is NaN


UNUSABLE = SampleFlag.NON_FINITE | SampleFlag.SATURATED


def flag_batch(
    channels: Mapping[str, np.ndarray],
    limits: Mapping[str, tuple[float, float]] | None = None,
) -> np.ndarray:
    """Flags for a batch of equally long channels: NON_FINITE where any channel is not
    finite, SATURATED where a channel with limits (low, high) is <= low or >= high."""
    lengths = {len(v) for v in channels.values()}
    if len(lengths) > 1:
        raise ValueError(f"channels differ in length: {sorted(lengths)}")
    n = lengths.pop() if lengths else 0
    flags = np.zeros(n, dtype=FLAG_DTYPE)
    for name, values in channels.items():
        values = np.asarray(values, float)
        flags[~np.isfinite(values)] |= FLAG_DTYPE(SampleFlag.NON_FINITE)
        if limits and name in limits:
            low, high = limits[name]
            with np.errstate(invalid="ignore"):
                flags[(values <= low) | (values >= high)] |= FLAG_DTYPE(SampleFlag.SATURATED)
    return flags


def usable(flags: np.ndarray) -> np.ndarray:
    """True where a sample's values can be used (no UNUSABLE bit set)."""
    return (np.asarray(flags) & UNUSABLE) == 0

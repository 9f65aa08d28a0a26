"""Input batches, bad-sample masks and a last-good-value hold shared by all stages.

A sample is *good* when it is finite, its magnitude is at most ``MAX_ABS_VALUE`` (larger
values are treated as saturated) and the caller's mask, typically ``flags == 0``, allows it.
Stages never let a bad sample reach their state: window stages give it zero weight,
recursive stages replace it by the last good value.
"""

import numpy as np

from friction_sensing.errors import InputDataError

MAX_ABS_VALUE = 1.0e9
"""Inputs with a larger magnitude are treated as saturated (in any unit used here)."""


def as_batch(name: str, values: object, length: int | None = None) -> np.ndarray:
    """Return ``values`` as a 1-D float64 array, checking its length if given."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 1:
        raise InputDataError(f'{name} must be a 1-D array, got shape {array.shape}')
    if length is not None and array.shape[0] != length:
        raise InputDataError(f'{name} has {array.shape[0]} samples, expected {length}')
    return array


def good_samples(values: np.ndarray, good: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask of samples that are finite, not saturated and allowed by ``good``."""
    mask = np.isfinite(values) & (np.abs(values) <= MAX_ABS_VALUE)
    if good is not None:
        allowed = np.asarray(good, dtype=bool)
        if allowed.shape != values.shape:
            raise InputDataError(
                f'good mask has shape {allowed.shape}, values have {values.shape}'
            )
        mask &= allowed
    return mask


class LastGoodHold:
    """Replace bad samples by the most recent good one (zero-order hold).

    Before the first good sample the output is ``initial``.
    """

    def __init__(self, initial: float = 0.0) -> None:
        self._last = float(initial)

    def process(self, values: np.ndarray, good: np.ndarray) -> np.ndarray:
        """Return ``values`` with every sample where ``good`` is False held."""
        n = values.shape[0]
        if n == 0:
            return values.astype(np.float64, copy=True)
        positions = np.where(good, np.arange(n), -1)
        np.maximum.accumulate(positions, out=positions)
        held = np.where(positions >= 0, values[np.maximum(positions, 0)], self._last)
        self._last = float(held[-1])
        return held

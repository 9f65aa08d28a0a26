"""Two-sided CUSUM (``method = "cusum"``, report §1.4.5) of the filtered mu against the
reference level (``reference_test``).

The sums g = max(0, g + step) of (+-(y - mu_r) / sigma_r - ``cusum_drift``) per independent
sample (divided by ``decorrelation_s`` in samples) restart at every change; a change fires
when one exceeds ``cusum_threshold`` and starts at that sum's last zero.
"""

import numpy as np

from friction_sensing.reference_test import ReferenceTest, WindowBatch


def cusum_sums(
    start: np.ndarray, deviation: np.ndarray, active: np.ndarray, drift: float,
    decorrelation: float,
) -> np.ndarray:
    """Upper and lower CUSUM g = max(0, g + step) per sample from the sums ``start``, in
    closed form: g[n] = S[n] - min(0, min_k<=n S[k]) with S the running sum of steps."""
    steps = np.stack((deviation - drift, -deviation - drift)) / decorrelation
    steps = np.where(active, steps, 0.0)
    totals = start[:, None] + np.cumsum(steps, axis=1)
    return totals - np.minimum(np.minimum.accumulate(totals, axis=1), 0.0)


class CusumTest(ReferenceTest):
    """The two sums across batches, with the index of each one's last zero."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self._cusum = np.zeros(2)
        self._cusum_zero = np.full(2, -1, dtype=np.int64)
        self._sums = np.zeros((2, 0))

    @property
    def threshold(self) -> float:
        return self._config.cusum_threshold

    def _statistic(
        self, ctx: WindowBatch, pos: int, established: np.ndarray, ref_mean: np.ndarray,
        ref_variance: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        armed = established & ctx.v[pos:]
        with np.errstate(over='ignore', invalid='ignore'):
            deviation = (ctx.y[pos:] - ref_mean) / np.sqrt(ref_variance)
        deviation = np.nan_to_num(deviation, nan=0.0, posinf=1e300, neginf=-1e300)
        self._sums = cusum_sums(self._cusum, np.where(armed, deviation, 0.0), armed,
                                self._config.cusum_drift, self._decorrelation)
        return armed, self._sums.max(axis=0)

    def _zeros(self, time: np.ndarray, stop: int) -> np.ndarray:
        """Absolute index of each sum's last zero, up to and including ``stop``."""
        zeros = np.where(self._sums[:, : stop + 1] <= 0.0, time[None, : stop + 1], -1)
        return np.maximum(np.maximum.accumulate(zeros, axis=1), self._cusum_zero[:, None])

    def _onset(
        self, ctx: WindowBatch, pos: int, stop: int, time: np.ndarray, ref_mean: np.ndarray
    ) -> int:
        zeros = self._zeros(time, stop)
        return int(zeros[int(np.argmax(self._sums[:, stop])), stop]) + 1

    def _carry(self, time: np.ndarray) -> None:
        self._cusum_zero = self._zeros(time, time.shape[0] - 1)[:, -1].copy()
        self._cusum = self._sums[:, -1].copy()

    def _restart(self, index: int) -> None:
        self._cusum = np.zeros(2)
        self._cusum_zero = np.full(2, index, dtype=np.int64)


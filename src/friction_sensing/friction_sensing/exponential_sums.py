"""Exponentially forgetting sums ``S[n] = lam S[n-1] + u[n]`` with carried lfilter state."""

import numpy as np
from scipy.signal import lfilter


def forgetting_factor(time_constant_s: float, sample_rate_hz: float) -> float:
    """Per-sample forgetting factor ``exp(-1 / (tau fs))`` of a time constant ``tau``."""
    return float(np.exp(-1.0 / (time_constant_s * sample_rate_hz)))


class ExponentialSum:
    """Exponentially forgetting sums of several channels (time on the last axis).

    The ratio of two such sums (e.g. of ``v x`` and of a validity mask ``v``) is an
    exponentially weighted mean that needs no start-up correction.
    """

    def __init__(self, factor: float, channels: int) -> None:
        if not 0.0 <= factor < 1.0:
            raise ValueError('factor must be in [0, 1)')
        self.factor = factor
        self._a = np.array([1.0, -factor])
        self._last = np.zeros(channels)

    def process(self, u: np.ndarray) -> np.ndarray:
        """Return the sums after each sample of the batch ``u`` (channels, n)."""
        if u.shape[1] == 0:
            return np.zeros(u.shape)
        zi = (self.factor * self._last)[:, None]
        out, _ = lfilter([1.0], self._a, u, axis=1, zi=zi)
        self._last = out[:, -1].copy()
        return out

    def restart(self) -> None:
        """Forget everything: the sums start again from zero."""
        self._last = np.zeros_like(self._last)

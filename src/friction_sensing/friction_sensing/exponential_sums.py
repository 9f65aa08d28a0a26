"""Exponentially forgetting sums ``S[n] = lam S[n-1] + u[n]`` with carried state."""

import numpy as np

from friction_sensing.linear_filters import StreamingFilter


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
        self._filter = StreamingFilter.exponential(factor, channels)

    def process(self, u: np.ndarray) -> np.ndarray:
        """Return the sums after each sample of the batch ``u`` (channels, n)."""
        return self._filter.process(u)

    @property
    def state(self) -> np.ndarray:
        """The sums after the last sample processed (a copy)."""
        return self._filter.state.copy()

    @state.setter
    def state(self, value: np.ndarray) -> None:
        self._filter.state = value

    def restart(self) -> None:
        """Forget everything: the sums start again from zero."""
        self._filter.state = 0.0

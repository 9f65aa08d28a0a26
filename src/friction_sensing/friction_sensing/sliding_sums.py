"""Sliding-window weighted sums in O(1) per sample, exactly independent of batch split.

A window sum ``sum_k w_k u[n-k]`` (k = 0 .. m-1, k = 0 newest) is the difference of
two prefix sums. The Hann window w_k = 0.5 - 0.5 cos(theta (k+1)), theta = 2 pi/(m+1)
(``scipy.signal.windows.hann(m + 2)[1:-1]``, no zero end points, sum (m+1)/2) is written
with the prefix sums of ``u`` and of ``u exp(-i theta j)``, whose phase is taken from a
table by the absolute index ``j mod (m+1)`` so it never drifts. To keep rounding errors
bounded the prefix sums restart from zero at every absolute index that is a multiple of
the re-sync period (the stored past prefix values are shifted by the same amount), so
the result is the same for any batch split.
"""

import numpy as np

from friction_sensing.delay_line import DelayLine

KERNELS = ('rect', 'hann')


def hann_weights(window: int) -> np.ndarray:
    """Hann weights used by ``SlidingWindowSum`` (index 0 = newest sample)."""
    theta = 2.0 * np.pi / (window + 1)
    return 0.5 - 0.5 * np.cos(theta * np.arange(1, window + 1))


class SlidingWindowSum:
    """Weighted sum over the last ``window`` samples of several channels.

    ``process(u)`` takes an array ``(channels, n)`` and returns the window sums
    ``(channels, n)``; samples before the start count as zero.
    """

    def __init__(self, window: int, channels: int, kernel: str = 'rect') -> None:
        if window < 1:
            raise ValueError('window must be >= 1')
        if kernel not in KERNELS:
            raise ValueError(f'kernel must be one of {KERNELS}')
        self.window = window
        self.kernel = kernel
        self.weight_total = float(window if kernel == 'rect' else (window + 1) / 2.0)
        self._period = max(1024, 8 * window)
        self._index = 0
        self._offset = np.zeros(channels)
        self._past = DelayLine(window, (channels,))
        if kernel == 'hann':
            phase = 2.0 * np.pi * np.arange(window + 1) / (window + 1)
            self._rotation = np.exp(1j * phase)
            self._offset_c = np.zeros(channels, dtype=np.complex128)
            self._past_c = DelayLine(window, (channels,), dtype=np.complex128)

    def process(self, u: np.ndarray) -> np.ndarray:
        """Return the window sums for the batch ``u`` of shape ``(channels, n)``."""
        n = u.shape[1]
        out = np.empty(u.shape, dtype=np.float64)
        start = 0
        while start < n:
            stop = min(n, start + self._period - self._index % self._period)
            out[:, start:stop] = self._segment(u[:, start:stop])
            if self._index % self._period == 0:
                self._resync()
            start = stop
        return out

    def _segment(self, u: np.ndarray) -> np.ndarray:
        n = u.shape[1]
        prefix = np.cumsum(np.concatenate((self._offset[:, None], u), axis=1), axis=1)[:, 1:]
        self._offset = prefix[:, -1].copy()
        total = prefix - self._past.process(prefix, (self.window,))[0]
        if self.kernel == 'rect':
            self._index += n
            return total
        phase = (self._index + np.arange(n)) % (self.window + 1)
        modulated = u * np.conj(self._rotation[phase])
        prefix_c = np.cumsum(np.concatenate((self._offset_c[:, None], modulated), axis=1), axis=1)[
            :, 1:
        ]
        self._offset_c = prefix_c[:, -1].copy()
        total_c = prefix_c - self._past_c.process(prefix_c, (self.window,))[0]
        rotation = self._rotation[(phase + 1) % (self.window + 1)]
        self._index += n
        return 0.5 * total - 0.5 * (rotation * total_c).real

    def _resync(self) -> None:
        self._past.subtract(self._offset)
        self._offset = np.zeros_like(self._offset)
        if self.kernel == 'hann':
            self._past_c.subtract(self._offset_c)
            self._offset_c = np.zeros_like(self._offset_c)

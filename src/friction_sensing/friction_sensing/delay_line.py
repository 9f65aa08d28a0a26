"""Ring buffer delay line addressed by absolute sample index."""

from collections.abc import Sequence

import numpy as np


class DelayLine:
    """Give ``x[j - d]`` for delays ``0 <= d <= max_delay`` in O(1) per read sample.

    Values before the first sample are ``0`` or, with ``fill_with_first``, the first
    sample (the stream is then assumed to have been constant before it started).
    Leading axes of the batches are channels; time is the last axis. Every batch must be
    read (``process``, or ``read`` for 1-D streams) and then stored (``process`` does both).
    """

    def __init__(
        self,
        max_delay: int,
        channels: tuple[int, ...] = (),
        fill_with_first: bool = False,
        dtype: type = np.float64,
    ) -> None:
        if max_delay < 0:
            raise ValueError('max_delay must be >= 0')
        self._size = max(max_delay, 1)
        self._max_delay = max_delay
        self._buffer = np.zeros((*channels, self._size), dtype=dtype)
        self._index = 0
        self._fill_pending = fill_with_first

    def process(self, x: np.ndarray, delays: Sequence[int]) -> np.ndarray:
        """Return ``x`` delayed by each of ``delays``, shape ``(len(delays),) + x.shape``,
        then store the batch."""
        self._fill(x)
        n = x.shape[-1]
        out = np.empty((len(delays), *x.shape), dtype=self._buffer.dtype)
        for k, delay in enumerate(delays):
            self._check(delay)
            from_buffer = min(delay, n)
            if from_buffer:
                slots = (self._index - delay + np.arange(from_buffer)) % self._size
                out[k, ..., :from_buffer] = self._buffer[..., slots]
            out[k, ..., from_buffer:] = x[..., : n - from_buffer]
        self.store(x)
        return out

    def read(self, x: np.ndarray, delays: np.ndarray, at: np.ndarray | None = None) -> np.ndarray:
        """For a 1-D batch ``x``: ``out[..., i] = x[at[i] - delays[..., i]]``, ``at``
        defaulting to every batch position; the batch is not stored."""
        self._fill(x)
        delays = np.asarray(delays)
        if delays.size and not 0 <= delays.min() <= delays.max() <= self._max_delay:
            raise ValueError(f'delays outside [0, {self._max_delay}]')
        positions = np.arange(x.shape[0]) if at is None else at
        source = positions - delays
        from_batch = x[np.maximum(source, 0)]
        from_buffer = self._buffer[(self._index + source) % self._size]
        return np.where(source >= 0, from_batch, from_buffer)

    def store(self, x: np.ndarray) -> None:
        """Append the batch ``x`` to the delay line."""
        self._fill(x)
        n = x.shape[-1]
        kept = min(n, self._size)
        slots = (self._index + n - kept + np.arange(kept)) % self._size
        self._buffer[..., slots] = x[..., n - kept :]
        self._index += n

    def subtract(self, offset: np.ndarray) -> None:
        """Subtract ``offset`` (one value per channel) from every stored sample."""
        self._buffer -= np.asarray(offset)[..., None]

    def _fill(self, x: np.ndarray) -> None:
        if self._fill_pending and x.shape[-1] > 0:
            self._buffer[...] = x[..., :1]
            self._fill_pending = False

    def _check(self, delay: int) -> None:
        if not 0 <= delay <= self._max_delay:
            raise ValueError(f'delay {delay} outside [0, {self._max_delay}]')

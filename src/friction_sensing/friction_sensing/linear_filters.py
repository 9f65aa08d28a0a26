"""Linear filters in numpy alone: Butterworth design and streaming state-space IIR.

``butterworth_sos`` designs a digital Butterworth low-pass (the report's baseline filter,
section 1.4.1, Figure 1.5) as second-order sections, as ``scipy.signal.butter(N, Wn,
output='sos')`` does: analog prototype poles, bilinear transform with pre-warping and
"nearest" pole-zero pairing with the poles closest to the unit circle last.

``StreamingFilter`` runs a linear time-invariant system

    s[n+1] = A s[n] + B u[n],    y[n] = C s[n] + D u[n]

on batches of several channels and carries its state between batches. The stream is cut
into chunks of N samples counted from the first sample; within a chunk starting in state
s0

    y = T u + F s0,    s_N = A^N s0 + G u,

with T the N x N lower-triangular Toeplitz matrix of the impulse response h[k]
(h[0] = D, h[k] = C A^(k-1) B), F the N rows C A^k and G the N columns A^(N-1-j) B;
N shrinks with the number of channels (``chunk_length``). A chunk that a batch leaves
unfinished is kept with zeros in place of the samples still to come and evaluated again,
with the same matrix products, when they arrive. Every output sample is thus computed by
the same operations whatever the batch split, so the output does not depend on it at
all; it differs from a sample-by-sample recursion only by rounding.

``BlockScheduledSum`` is the first-order recurrence ``S[n] = a S[n-1] + u[n]`` with a
factor ``a`` per block of samples (counted from the first sample), vectorised over the
blocks in the same split-independent way.
"""

import numpy as np

MAX_CHUNK = 128
"""Longest chunk of ``StreamingFilter`` (samples)."""
CHUNK_WORK = 2**17
"""Bound on channels x N^2 of a chunk product: cheap, and one thread in BLAS."""


def chunk_length(channels: int) -> int:
    """Chunk length N of a ``StreamingFilter`` with ``channels`` channels (power of 2)."""
    n = MAX_CHUNK
    while n > 8 and channels * n * n > CHUNK_WORK:
        n //= 2
    return n


def butterworth_sos(order: int, cutoff_hz: float, sample_rate_hz: float) -> np.ndarray:
    """Butterworth low-pass second-order sections ``(sections, 6)`` rows [b0 b1 b2 1 a1 a2]."""
    if order < 1:
        raise ValueError('order must be >= 1')
    if not 0.0 < cutoff_hz < 0.5 * sample_rate_hz:
        raise ValueError('cutoff_hz must lie between 0 and the Nyquist frequency')
    # Analog prototype poles on the unit circle, left half-plane.
    m = np.arange(-order + 1, order, 2)
    prototype = -np.exp(1j * np.pi * m / (2 * order))
    # Pre-warp the cut-off to the analog frequency that the bilinear map sends to it
    # (at a normalised sample rate of 2, as scipy does), then scale the prototype.
    fs2 = 4.0
    warped = fs2 * np.tan(np.pi * cutoff_hz / sample_rate_hz)
    analog = warped * prototype
    gain = float(np.real(warped**order / np.prod(fs2 - analog)))
    poles = (fs2 + analog) / (fs2 - analog)
    # All zeros map to z = -1. An odd order adds a pole and a zero at z = 0.
    zeros = [-1.0] * order
    real = list(np.real(poles[np.abs(poles.imag) == 0.0]))
    upper = poles[poles.imag > 0.0]
    if order % 2:
        real.append(0.0)
        zeros.append(0.0)
    sections = []
    # "Worst" (closest to the unit circle) first; the list is reversed at the end.
    for pole in sorted(upper, key=lambda p: abs(1.0 - abs(p))):
        z1 = _pop_nearest(zeros, pole)
        z2 = _pop_nearest(zeros, pole)
        sections.append(([z1, z2], [pole, np.conj(pole)]))
    real.sort(key=lambda p: abs(1.0 - abs(p)))
    for p1, p2 in zip(real[::2], real[1::2], strict=True):
        z1 = _pop_nearest(zeros, p1)
        z2 = _pop_nearest(zeros, p1)
        sections.append(([z1, z2], [p1, p2]))
    sos = np.array(
        [np.r_[np.real(np.poly(z)), np.real(np.poly(p))] for z, p in reversed(sections)]
    )
    sos[0, :3] *= gain
    return sos


def lead_sos(
    response_hz: float, damping: float, cutoff_hz: float, sample_rate_hz: float
) -> np.ndarray:
    """One section ``(1, 6)`` cancelling a second-order lag ``w^2 / (s^2 + 2 z w s + w^2)``
    (w = 2 pi ``response_hz``, z = ``damping``) below a second-order Butterworth roll-off
    at ``cutoff_hz``: H(s) = (s^2/w^2 + 2 z s/w + 1) / (s^2/wc^2 + sqrt(2) s/wc + 1),
    unit gain at DC, by the bilinear transform with the roll-off pre-warped."""
    if not 0.0 < cutoff_hz < 0.5 * sample_rate_hz:
        raise ValueError('cutoff_hz must lie between 0 and the Nyquist frequency')
    if response_hz <= 0.0 or damping <= 0.0:
        raise ValueError('response_hz and damping must be positive')
    k = 2.0 * sample_rate_hz
    w = 2.0 * np.pi * response_hz
    wc = k * np.tan(np.pi * cutoff_hz / sample_rate_hz)
    num = (1.0 / w**2, 2.0 * damping / w, 1.0)
    den = (1.0 / wc**2, np.sqrt(2.0) / wc, 1.0)

    def digital(c2: float, c1: float, c0: float) -> np.ndarray:
        return np.array([c2 * k * k + c1 * k + c0, 2.0 * (c0 - c2 * k * k),
                         c2 * k * k - c1 * k + c0])

    b, a = digital(*num), digital(*den)
    return np.r_[b / a[0], a / a[0]][None, :]


def _pop_nearest(zeros: list[float], pole: complex) -> float:
    """Remove and return the zero nearest to ``pole``."""
    index = int(np.argmin(np.abs(np.asarray(zeros) - pole)))
    return zeros.pop(index)


class StreamingFilter:
    """A linear state-space filter applied to ``(channels, n)`` batches with carried state.

    The state has shape ``(channels, order)``; it starts at zero. ``unit_steady_state`` is
    the state reached under a constant unit input (default: solved from A and B).
    """

    def __init__(
        self,
        a: np.ndarray,
        b: np.ndarray,
        c: np.ndarray,
        d: float,
        channels: int = 1,
        unit_steady_state: np.ndarray | None = None,
    ) -> None:
        a = np.atleast_2d(np.asarray(a, np.float64))
        b = np.asarray(b, np.float64).reshape(-1)
        c = np.asarray(c, np.float64).reshape(-1)
        order = a.shape[0]
        if unit_steady_state is None:
            unit_steady_state = np.linalg.solve(np.eye(order) - a, b)
        self._unit_steady_state = np.asarray(unit_steady_state, np.float64)
        self._n = size = chunk_length(channels)
        powers = np.empty((size + 1, order, order))
        powers[0] = np.eye(order)
        for k in range(size):
            powers[k + 1] = a @ powers[k]
        self._powers_t = powers.transpose(0, 2, 1).copy()  # (A^k)^T
        free = self._powers_t[:size] @ c  # (N, order): rows C A^k
        impulse = np.r_[d, free[:-1] @ b]
        lag = np.arange(size)[:, None] - np.arange(size)[None, :]
        toeplitz = np.where(lag >= 0, impulse[np.clip(lag, 0, None)], 0.0)
        self._input = powers[size - 1::-1] @ b  # (N, order): rows (A^(N-1-j) B)^T
        # [chunk inputs, start state] @ step = [chunk outputs, state after the chunk]
        self._step = np.block([[toeplitz.T, self._input], [free.T, self._powers_t[size]]])
        self._work = np.zeros((channels, size + order))
        self._filled = 0

    @property
    def state(self) -> np.ndarray:
        """State ``(channels, order)`` after the last sample processed."""
        k, size = self._filled, self._n
        start = self._work[:, size:]
        return start @ self._powers_t[k] + self._work[:, :k] @ self._input[size - k:]

    @state.setter
    def state(self, value: np.ndarray) -> None:
        """Set the state; the next sample starts a chunk."""
        self._work[:, : self._n] = 0.0
        self._work[:, self._n :] = value
        self._filled = 0

    @classmethod
    def from_sos(cls, sos: np.ndarray, channels: int = 1) -> 'StreamingFilter':
        """A cascade of second-order sections; the state is ``sosfilt``'s ``zi`` flattened
        section by section (transposed direct form II)."""
        sos = np.asarray(sos, np.float64)
        a = np.zeros((0, 0))
        b = c = steady = np.zeros(0)
        d = level = 1.0
        for row in sos:
            b0, b1, b2, a1, a2 = row[[0, 1, 2, 4, 5]] / row[3]
            a_s = np.array([[-a1, 1.0], [-a2, 0.0]])
            b_s = np.array([b1 - a1 * b0, b2 - a2 * b0])
            c_s = np.array([1.0, 0.0])
            # Section by section, as sosfilt_zi: solving the whole cascade at once is
            # ill-conditioned for high orders and low cut-offs.
            steady = np.r_[steady, level * np.linalg.solve(np.eye(2) - a_s, b_s)]
            level *= (b0 + b1 + b2) / (1.0 + a1 + a2)
            n = a.shape[0]
            joined = np.zeros((n + 2, n + 2))
            joined[:n, :n] = a
            joined[n:, :n] = np.outer(b_s, c)
            joined[n:, n:] = a_s
            a, b, c, d = joined, np.r_[b, b_s * d], np.r_[b0 * c, c_s], b0 * d
        return cls(a, b, c, d, channels, steady)

    @classmethod
    def exponential(cls, factor: float, channels: int = 1) -> 'StreamingFilter':
        """``y[n] = factor y[n-1] + u[n]``; the state is the previous output."""
        return cls(np.array([[factor]]), np.ones(1), np.array([factor]), 1.0, channels)

    def hold_steady(self, level: np.ndarray) -> None:
        """Set the state to the steady state of a constant input ``level`` per channel."""
        self.state = np.asarray(level, np.float64).reshape(-1, 1) * self._unit_steady_state

    def process(self, u: np.ndarray) -> np.ndarray:
        """Filter one batch ``(channels, n)`` and return the output ``(channels, n)``."""
        u = np.asarray(u, np.float64)
        n = u.shape[1]
        out = np.empty(u.shape)
        size = self._n
        done = 0
        while done < n:
            k = self._filled
            take = min(size - k, n - done)
            self._work[:, k : k + take] = u[:, done : done + take]
            result = self._work @ self._step
            out[:, done : done + take] = result[:, k : k + take]
            done += take
            self._filled = k + take
            if self._filled == size:
                self._work[:, :size] = 0.0
                self._work[:, size:] = result[:, size:]
                self._filled = 0
        return out


class BlockScheduledSum:
    """``S[n] = a S[n-1] + u[n]`` of several channels with a factor ``a`` per block.

    Blocks are ``block`` samples long, counted from the first sample; the caller gives
    the factor of every block that starts in a batch (see ``block_starts``). Within a
    block ``S[k] = a^(k+1) S0 + Z[k]``: the zero-state sums Z of all the blocks of a batch
    are computed together and the block-start sums S0 carried from block to block.
    """

    def __init__(self, block: int, channels: int) -> None:
        self._block = block
        self._start = np.zeros(channels)  # sums before the current block
        self._partial = np.zeros(channels)  # its zero-state sums so far
        self._filled = 0
        self._factor = 0.0

    def block_starts(self, n: int) -> np.ndarray:
        """Positions in the next batch of ``n`` samples where a block starts."""
        return np.arange(-self._filled % self._block, n, self._block)

    def process(self, u: np.ndarray, factors: np.ndarray) -> np.ndarray:
        """Sums ``(channels, n)`` of a batch ``u``; ``factors`` of the blocks it starts."""
        channels, n = u.shape
        width, offset = self._block, self._filled
        if n == 0:
            return np.zeros((channels, 0))
        factors = np.r_[self._factor, factors] if offset else np.asarray(factors, np.float64)
        end = offset + n
        self._factor = float(factors[-1])
        self._filled = end % width
        if not factors.any():  # every sum is its input; only the last one matters
            self._start = u[:, -1].copy() if self._filled == 0 else np.zeros(channels)
            self._partial = np.zeros(channels) if self._filled == 0 else u[:, -1].copy()
            return u.astype(np.float64)
        rows = factors.shape[0]
        zero_state = np.zeros((channels, rows * width))
        zero_state[:, offset:end] = u
        zero_state = zero_state.reshape(channels, rows, width)
        if offset:
            zero_state[:, 0, offset - 1] = self._partial
        for k in range(1, width if rows > 1 else end):
            zero_state[:, :, k] += factors * zero_state[:, :, k - 1]
        powers = np.cumprod(np.repeat(factors[:, None], width, axis=1), axis=1)  # a^(k+1)
        starts = np.empty((channels, rows))
        sums = self._start
        for row in range(rows):
            starts[:, row] = sums
            sums = powers[row, -1] * sums + zero_state[:, row, -1]
        if self._filled:
            self._start = starts[:, -1].copy()
            self._partial = zero_state[:, -1, self._filled - 1].copy()
        else:
            self._start = sums
            self._partial = np.zeros(channels)
        total = zero_state + powers[None] * starts[:, :, None]
        return total.reshape(channels, -1)[:, offset:end]

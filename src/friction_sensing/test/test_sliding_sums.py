"""Sliding window sums, delay line and exponential sums: accuracy and batch invariance."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.signal.windows import hann

from friction_sensing.delay_line import DelayLine
from friction_sensing.exponential_sums import ExponentialSum, forgetting_factor
from friction_sensing.sliding_sums import SlidingWindowSum, hann_weights

RNG = np.random.default_rng(11)
SIGNAL = RNG.normal(1500.0, 100.0, (2, 3000))
CUTS = st.lists(st.integers(0, SIGNAL.shape[1]), max_size=12).map(sorted)


def test_hann_weights_are_scipy_hann_without_zero_ends():
    np.testing.assert_allclose(hann_weights(9), hann(11)[1:-1], rtol=0, atol=1e-15)
    assert hann_weights(99).sum() == pytest.approx(50.0, rel=1e-12)


@pytest.mark.parametrize('kernel', ['rect', 'hann'])
@pytest.mark.parametrize('window', [1, 7, 100])
def test_window_sum_matches_direct_convolution(kernel, window):
    # 20000 samples cross several re-sync periods (max(1024, 8 m)).
    u = RNG.normal(1500.0, 100.0, (2, 20000))
    weights = hann_weights(window) if kernel == 'hann' else np.ones(window)
    expected = np.stack([np.convolve(row, weights)[: u.shape[1]] for row in u])
    out = SlidingWindowSum(window, 2, kernel).process(u)
    np.testing.assert_allclose(out, expected, rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(cuts=CUTS, kernel=st.sampled_from(['rect', 'hann']))
def test_window_sum_is_independent_of_batch_split(cuts, kernel):
    whole = SlidingWindowSum(37, 2, kernel).process(SIGNAL)
    split = SlidingWindowSum(37, 2, kernel)
    parts = [split.process(part) for part in np.split(SIGNAL, cuts, axis=1)]
    np.testing.assert_allclose(np.concatenate(parts, axis=1), whole, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(cuts=st.lists(st.integers(0, 200), max_size=10).map(sorted))
def test_delay_line_gives_delayed_samples_for_any_split(cuts):
    x = np.arange(1.0, 201.0)
    delays = (0, 1, 5, 9)
    line = DelayLine(9)
    out = np.concatenate([line.process(part, delays) for part in np.split(x, cuts)], axis=1)
    for row, delay in zip(out, delays, strict=True):
        expected = np.r_[np.zeros(delay), x[: x.size - delay]]
        np.testing.assert_array_equal(row, expected)


def test_delay_line_read_with_per_sample_delays_and_first_value_fill():
    line = DelayLine(4, fill_with_first=True)
    first = np.array([5.0, 6.0, 7.0])
    line.store(first)
    second = np.array([8.0, 9.0])
    # x = 5 5 5 5 | 5 6 7 | 8 9 ; read 8 with delay 4 -> 5 (fill), 9 with delay 1 -> 8.
    np.testing.assert_array_equal(line.read(second, np.array([4, 1])), [5.0, 8.0])
    with pytest.raises(ValueError, match='outside'):
        line.read(second, np.array([5, 0]))


@settings(max_examples=30, deadline=None)
@given(cuts=CUTS)
def test_exponential_sum_matches_lfilter_for_any_split(cuts):
    factor = forgetting_factor(0.5, 400.0)
    expected = lfilter([1.0], [1.0, -factor], SIGNAL, axis=1)
    sums = ExponentialSum(factor, 2)
    out = np.concatenate([sums.process(p) for p in np.split(SIGNAL, cuts, axis=1)], axis=1)
    np.testing.assert_allclose(out, expected, rtol=1e-9)

"""Numpy-only linear filters against scipy.signal, and their batch-split independence."""

from pathlib import Path
import subprocess
import sys

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.signal import bilinear, butter, lfilter, sosfilt, sosfilt_zi

from friction_sensing.linear_filters import (
    MAX_CHUNK,
    BlockScheduledSum,
    StreamingFilter,
    butterworth_sos,
    chunk_length,
    lead_sos,
)

FS = 400.0
PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def split(x: np.ndarray, cuts: list[int]) -> list[np.ndarray]:
    return np.split(x, sorted(cuts), axis=-1)


@pytest.mark.parametrize('order', range(1, 9))
@pytest.mark.parametrize('cutoff_hz', [0.3, 1.0, 4.0, 50.0, 150.0, 190.0])
def test_butterworth_design_matches_scipy(order, cutoff_hz):
    expected = butter(order, cutoff_hz, fs=FS, output='sos')
    np.testing.assert_allclose(butterworth_sos(order, cutoff_hz, FS), expected, rtol=1e-10)


@pytest.mark.parametrize(('order', 'cutoff_hz'), [(0, 1.0), (2, 0.0), (2, 200.0)])
def test_butterworth_design_rejects_bad_arguments(order, cutoff_hz):
    with pytest.raises(ValueError):
        butterworth_sos(order, cutoff_hz, FS)


@pytest.mark.parametrize(('order', 'cutoff_hz'), [(1, 1.0), (2, 1.0), (2, 4.0), (5, 20.0)])
def test_sos_cascade_matches_sosfilt(order, cutoff_hz):
    rng = np.random.default_rng(order)
    sos = butter(order, cutoff_hz, fs=FS, output='sos')
    x = 1000.0 + 100.0 * rng.standard_normal(50_000)
    zi = 50.0 * rng.standard_normal((sos.shape[0], 2))
    expected, final = sosfilt(sos, x, zi=zi)
    stream = StreamingFilter.from_sos(sos)
    stream.state = zi.reshape(1, -1)
    out = stream.process(x[None, :])[0]
    scale = np.abs(expected).max()
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(stream.state.reshape(final.shape), final, atol=1e-10 * scale)


@pytest.mark.parametrize(('order', 'cutoff_hz'), [(2, 1.0), (4, 2.0), (6, 0.5)])
def test_steady_state_matches_sosfilt_zi(order, cutoff_hz):
    sos = butter(order, cutoff_hz, fs=FS, output='sos')
    stream = StreamingFilter.from_sos(sos)
    stream.hold_steady(np.array([1200.0]))
    np.testing.assert_allclose(stream.state[0], 1200.0 * sosfilt_zi(sos).ravel(), rtol=1e-12)
    np.testing.assert_allclose(stream.process(np.full((1, 3000), 1200.0)), 1200.0, rtol=1e-11)


def test_exponential_matches_lfilter_on_several_channels():
    rng = np.random.default_rng(4)
    factor = 0.9995
    u = rng.standard_normal((3, 40_000)) + np.array([[0.0], [5.0], [-2.0]])
    last = np.array([1.0, -3.0, 250.0])
    expected, _ = lfilter([1.0], [1.0, -factor], u, axis=1, zi=factor * last[:, None])
    stream = StreamingFilter.exponential(factor, 3)
    stream.state = last[:, None]
    out = stream.process(u)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-10 * np.abs(expected).max())
    np.testing.assert_allclose(stream.state[:, 0], out[:, -1], rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 3 * MAX_CHUNK + 7), max_size=10),
    kind=st.sampled_from(['sos', 'exponential', 'exponential, 80 channels']),
)
def test_streaming_filter_output_is_independent_of_batch_split(cuts, kind):
    channels = 80 if kind.endswith('80 channels') else 2
    rng = np.random.default_rng(5)
    u = 900.0 + 80.0 * rng.standard_normal((channels, 3 * MAX_CHUNK + 7))

    def build() -> StreamingFilter:
        if kind == 'sos':
            stream = StreamingFilter.from_sos(butterworth_sos(3, 2.0, FS), channels)
            stream.hold_steady(u[:, 0])
            return stream
        return StreamingFilter.exponential(0.99, channels)

    whole = build().process(u)
    stream = build()
    parts = np.concatenate([stream.process(part) for part in split(u, cuts)], axis=1)
    np.testing.assert_array_equal(parts, whole)
    if kind != 'sos':
        np.testing.assert_allclose(whole, lfilter([1.0], [1.0, -0.99], u, axis=1), rtol=1e-12)


def test_chunks_are_shorter_for_many_channels():
    assert chunk_length(1) == MAX_CHUNK
    assert chunk_length(80) < MAX_CHUNK


def scheduled_reference(u, factors_per_sample, state):
    out = np.empty_like(u)
    for n in range(u.shape[1]):
        state = factors_per_sample[n] * state + u[:, n]
        out[:, n] = state
    return out


@settings(max_examples=40, deadline=None)
@given(
    cuts=st.lists(st.integers(0, 500), max_size=10),
    block=st.sampled_from([1, 7, 40]),
    seed=st.integers(0, 2**31),
)
def test_block_scheduled_sum_matches_a_recursion_for_any_split(cuts, block, seed):
    rng = np.random.default_rng(seed)
    n = 500
    u = rng.standard_normal((2, n)) + 3.0
    blocks = -(-n // block)
    factors = np.where(rng.random(blocks) < 0.3, 0.0, rng.uniform(0.5, 0.9999, blocks))
    expected = scheduled_reference(u, np.repeat(factors, block)[:n], np.zeros(2))
    sums = BlockScheduledSum(block, 2)
    parts, start = [], 0
    for part in split(u, cuts):
        count = part.shape[1]
        begins = sums.block_starts(count)
        parts.append(sums.process(part, factors[(start + begins) // block]))
        start += count
    out = np.concatenate(parts, axis=1)
    np.testing.assert_allclose(out, expected, rtol=1e-12, atol=1e-12)
    whole = BlockScheduledSum(block, 2)
    np.testing.assert_array_equal(out, whole.process(u, factors[whole.block_starts(n) // block]))


def test_node_modules_do_not_import_scipy():
    pytest.importorskip('rclpy')
    code = (
        'import sys\n'
        'import friction_sensing.filter_node, friction_sensing.steering_compensation_node\n'
        'import friction_sensing.change_detector_node\n'
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'scipy'))\n"
    )
    result = subprocess.run(
        [sys.executable, '-c', code], cwd=PACKAGE_ROOT, capture_output=True, text=True,
        check=True,
    )
    assert result.stdout.strip() == '[]'


def test_lead_cancels_a_second_order_lag():
    """A 1.2 Hz, 0.7 lag then the lead: the 0.25 Hz steering comes out delayed only by the
    3 Hz roll-off (~0.075 s), while the lag alone delays it by ~0.18 s."""
    w = 2 * np.pi * 1.2
    b, a = bilinear([w * w], [1.0, 2 * 0.7 * w, w * w], FS)
    t = np.arange(int(40 * FS)) / FS
    steering = np.sin(2 * np.pi * 0.25 * t)
    lagged = lfilter(b, a, steering)
    led = sosfilt(lead_sos(1.2, 0.7, 3.0, FS), lagged)
    settled = t > 10

    def delay(y):
        lags = np.arange(0, int(0.5 * FS))
        scores = [np.dot(steering[settled][: -lags[-1]], y[settled][k : k - lags[-1] or None])
                  for k in lags]
        return lags[int(np.argmax(scores))] / FS

    roll_off = sosfilt(butter(2, 3.0, fs=FS, output='sos'), steering)
    assert 0.15 < delay(lagged) < 0.22
    assert delay(led) == pytest.approx(delay(roll_off), abs=0.01)
    assert np.ptp(led[settled]) == pytest.approx(2.0, rel=0.03)


def test_lead_has_unit_dc_gain_and_checks_its_arguments():
    sos = lead_sos(1.2, 0.7, 3.0, FS)
    assert np.sum(sos[0, :3]) / np.sum(sos[0, 3:]) == pytest.approx(1.0)
    for args in ((0.0, 0.7, 3.0), (1.2, 0.0, 3.0), (1.2, 0.7, 250.0)):
        with pytest.raises(ValueError):
            lead_sos(*args, FS)

"""Accelerometer aided filter (section 1.4.3, eq. 1.8-1.10)."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.signal import butter, sosfilt

from friction_sensing.accel_aided import AccelAidedConfig, AccelAidedFilter
from friction_sensing.errors import ConfigError
from friction_sensing.hann_mean import MovingStats

from batch_checks import assert_split_invariant

FS = 400.0


def vibrating_wheel(seconds, shift, seed, gain=150.0, band=(0.5, 20.0)):
    """Force disturbed by wheel vibration that the vertical accelerometer sees
    ``shift`` samples earlier (force = level - gain * vib(t - shift))."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    sos = butter(2, band, btype='band', fs=FS, output='sos')
    vibration = sosfilt(sos, rng.standard_normal(n + 20))
    vibration /= vibration.std()
    accel = 9.81 + 3.0 * vibration[10 : n + 10] + 0.1 * rng.standard_normal(n)
    force = 1200.0 - gain * vibration[10 - shift : n + 10 - shift] + 10 * rng.standard_normal(n)
    return force, accel


@pytest.mark.parametrize('shift', [-2, 0, 3])
def test_delay_search_finds_the_injected_shift(shift):
    force, accel = vibrating_wheel(20.0, shift, seed=1)
    out = AccelAidedFilter(AccelAidedConfig(), FS).process(force, accel)
    settled = slice(int(2 * FS), None)
    assert np.mean(out.delay_samples[settled] == shift) > 0.95
    assert np.median(out.scale[settled]) == pytest.approx(150.0 / 3.0, rel=0.05)
    assert np.median(out.correlation[settled]) < -0.95


def test_accelerometer_removes_low_frequency_vibration_noise():
    force, accel = vibrating_wheel(60.0, 2, seed=2)
    aided = AccelAidedFilter(AccelAidedConfig(), FS).process(force, accel).force_n
    mean = MovingStats(110).process(force).mean  # same total window length
    settled = slice(int(12 * FS), None)
    assert aided[settled].std() < 0.1 * mean[settled].std()
    assert aided[settled].mean() == pytest.approx(1200.0, abs=2.0)


def test_step_reaches_new_level_within_about_the_total_window():
    force, accel = vibrating_wheel(20.0, 1, seed=3, gain=20.0)
    force[int(10 * FS) :] -= 600.0
    out = AccelAidedFilter(AccelAidedConfig(), FS).process(force, accel).force_n
    step = int(10 * FS)
    # 3 samples shift delay + 10 smoothing + 100 secondary window: half way by ~60 samples.
    half = np.argmax(out[step:] < 900.0)
    assert 45 <= half <= 75
    assert out[step + 200 : step + 400].mean() == pytest.approx(600.0, abs=10.0)


def test_flagged_and_nan_samples_do_not_poison_the_output():
    force, accel = vibrating_wheel(10.0, 0, seed=4)
    good = np.ones(force.size, bool)
    good[1000:1100] = False
    force[1000:1050] = np.nan
    accel[1050:1100] = 1e15
    out = AccelAidedFilter(AccelAidedConfig(), FS).process(force, accel, good, good)
    assert np.all(np.isfinite(out.force_n))
    assert np.all(np.abs(out.force_n[400:] - 1200.0) < 60.0)


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(0, 2000), max_size=10).map(sorted))
def test_batch_split_invariance(cuts):
    force, accel = vibrating_wheel(5.0, 1, seed=5)
    force = force[:2000]
    accel = accel[:2000]
    force[300] = np.nan
    assert_split_invariant(lambda: AccelAidedFilter(AccelAidedConfig(), FS), [force, accel],
                           cuts)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-1e300, 1e300), st.floats(-1e300, 1e300)), min_size=1, max_size=150
    )
)
def test_output_is_finite_for_any_finite_input(pairs):
    force, accel = np.array(pairs).T
    out = AccelAidedFilter(AccelAidedConfig(correlation_window_s=0.05), FS).process(force, accel)
    for field in out:
        assert np.all(np.isfinite(field))


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [
        ({'delays_samples': ()}, 'empty'),
        ({'delays_samples': (0, 0)}, 'duplicates'),
        ({'correlation_window_s': -0.5}, 'correlation_window_s'),
        ({'delays_samples': (0.5,)}, 'integer'),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        AccelAidedConfig(**kwargs)

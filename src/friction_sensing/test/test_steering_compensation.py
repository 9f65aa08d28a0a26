"""Steering compensation with the lateral accelerometer (section 2.2)."""

from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.signal import butter, sosfilt, sosfiltfilt

from friction_sensing.errors import ConfigError
from friction_sensing.steering_compensation import (
    SteeringCompensationConfig,
    SteeringCompensator,
)

from batch_checks import assert_split_invariant

FS = 400.0


def steering_run(seconds, lag, scale, seed, steer_std=1.5):
    """Force = level + noise + scale * a(t - lag); a = steering lateral acceleration."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    sos = butter(2, [0.05, 0.5], btype='band', fs=FS, output='sos')
    steer = sosfilt(sos, rng.standard_normal(n + 800))
    steer *= steer_std / steer.std()
    accel = steer[400 : n + 400] + 0.3 * rng.standard_normal(n)
    injected = scale * steer[400 - lag : n + 400 - lag]
    noise = 50.0 * rng.standard_normal(n)
    return 1200.0 + injected + noise, accel, injected, noise


CORE = SteeringCompensationConfig(
    model='additive', lead_response_hz=0.0, regression_cutoff_hz=0.0, scale_time_constant_s=30.0,
    cross_axis_removal=False,
)
"""The section 2.2 compensation alone (these runs have no vertical acceleration)."""
SLOW = replace(CORE, scale_time_constant_s=120.0, scale_prior_accel_std_mps2=0.3)
"""A slow, strongly regularised scale: the prior's effect below is easy to compute."""


def test_removes_an_injected_scaled_and_delayed_acceleration_component():
    force, accel, injected, noise = steering_run(240.0, 40, 80.0, seed=1)
    out = SteeringCompensator(SLOW, FS).process(force, accel)
    settled = slice(int(60 * FS), None)
    residual = out.force_n - 1200.0 - noise
    assert residual[settled].std() < 0.25 * injected[settled].std()
    assert np.mean(out.lag_samples[settled] == 40) > 0.9
    # The prior (0.3 m/s^2 against 1.5 m/s^2) shrinks the scale by about 4 %.
    assert np.median(out.scale[settled]) == pytest.approx(80.0 * 2.25 / 2.34, rel=0.03)


def test_negative_lags_delay_the_output():
    force, accel, injected, noise = steering_run(120.0, -20, 60.0, seed=2)
    config = replace(CORE, lag_min_s=-0.1, lag_max_s=0.1)
    compensator = SteeringCompensator(config, FS)
    out = compensator.process(force, accel)
    assert compensator.output_delay == 40
    settled = slice(int(40 * FS), None)
    assert np.mean(out.lag_samples[settled] == -20) > 0.9
    residual = out.force_n[40:] - 1200.0 - noise[:-40]
    assert residual[int(40 * FS) :].std() < 0.25 * injected.std()


def test_scale_stays_at_initial_value_when_driving_straight():
    force, accel, _, _ = steering_run(60.0, 0, 0.0, seed=3, steer_std=0.01)
    config = replace(SLOW, initial_scale_n_per_mps2=25.0)
    out = SteeringCompensator(config, FS).process(force, accel)
    assert np.all(np.abs(out.scale - 25.0) < 1.0)


def test_default_scale_adapts_within_a_minute():
    force, accel, injected, noise = steering_run(90.0, 40, 80.0, seed=6)
    out = SteeringCompensator(CORE, FS).process(force, accel)
    settled = slice(int(45 * FS), None)
    assert np.median(out.scale[settled]) == pytest.approx(80.0, rel=0.1)
    residual = out.force_n - 1200.0 - noise
    assert residual[settled].std() < 0.3 * injected[settled].std()


def test_bad_force_samples_are_held_and_reported_bad():
    force, accel, _, _ = steering_run(20.0, 10, 50.0, seed=4)
    flags = np.zeros(force.size, bool)
    flags[2000:2100] = True
    force[2000:2050] = np.nan
    accel[2050:2100] = np.inf
    config = replace(CORE, gate_force_n=0.0)
    out = SteeringCompensator(config, FS).process(force, accel, ~flags, ~flags)
    assert np.all(np.isfinite(out.force_n))
    np.testing.assert_array_equal(out.good, ~flags)
    assert np.all(np.abs(out.force_n - 1200.0) < 400.0)


def test_gate_marks_a_strong_steering_transient_not_good():
    n = int(10 * FS)
    accel = np.zeros(n)
    accel[int(5 * FS) : int(6 * FS)] = 3.0
    force = 1200.0 + 100.0 * accel
    config = replace(
        CORE,
        initial_scale_n_per_mps2=100.0, scale_prior_accel_std_mps2=100.0, lpf_cutoff_hz=20.0,
        gate_force_n=130.0,
    )
    out = SteeringCompensator(config, FS).process(force, accel)
    gated = np.flatnonzero(~out.good)
    # 300 N of correction > gate_force_n 130 N, plus the 0.25 s hold
    assert gated[0] == pytest.approx(5 * FS, abs=0.02 * FS)
    assert gated[-1] == pytest.approx(6.25 * FS, abs=0.03 * FS)
    assert gated.size == gated[-1] - gated[0] + 1
    assert SteeringCompensator(replace(config, gate_force_n=0.0), FS).process(
        force, accel
    ).good.all()
    # the gate holds below gate_below_speed_mps only
    slow = SteeringCompensator(config, FS).process(force, accel, speed_mps=np.full(n, 5.0))
    np.testing.assert_array_equal(slow.good, out.good)
    fast = SteeringCompensator(config, FS).process(force, accel, speed_mps=np.full(n, 20.0))
    assert fast.good.all()


@settings(max_examples=25, deadline=None)
@given(cuts=st.lists(st.integers(0, 3000), max_size=10).map(sorted))
def test_batch_split_invariance(cuts):
    force, accel, _, _ = steering_run(7.5, 12, 70.0, seed=5)
    force[100] = np.nan
    config = replace(CORE, lag_min_s=-0.02, delay_time_constant_s=1.0)
    assert_split_invariant(lambda: SteeringCompensator(config, FS), [force, accel], cuts)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-1e300, 1e300), st.floats(-1e300, 1e300)), min_size=1, max_size=150
    )
)
def test_output_is_finite_for_any_finite_input(pairs):
    force, accel = np.array(pairs).T
    out = SteeringCompensator(CORE, FS).process(force, accel)
    assert np.all(np.isfinite(out.force_n))
    assert np.all(np.isfinite(out.scale))


@pytest.mark.parametrize(
    ('kwargs', 'message'),
    [
        ({'lag_min_s': 0.3, 'lag_max_s': 0.1}, 'lag_max_s'),
        ({'lag_step_s': 0.0}, 'lag_step_s'),
        ({'scale_time_constant_s': -1.0}, 'scale_time_constant_s'),
        ({'enabled': 'yes'}, 'enabled'),
        ({'model': 'linear'}, 'unknown steering.model'),
        ({'max_relative_correction': 1.0}, 'max_relative_correction'),
        ({'cross_axis_low_hz': 30.0, 'cross_axis_high_hz': 5.0}, 'cross_axis_high_hz'),
        ({'cross_axis_removal': 1}, 'cross_axis_removal must be a bool'),
        ({'lead_response_hz': -1.0}, 'lead_response_hz'),
    ],
)
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SteeringCompensationConfig(**kwargs)


@pytest.mark.parametrize(('kwargs', 'name'), [
    ({'lead_response_hz': 1.2, 'lead_cutoff_hz': 250.0}, 'steering.lead_cutoff_hz'),
    ({'cross_axis_removal': True, 'cross_axis_high_hz': 300.0}, 'steering.cross_axis_high_hz'),
])
def test_a_cutoff_above_the_nyquist_frequency_names_its_parameter(kwargs, name):
    with pytest.raises(ConfigError, match=f'{name} = .* must be below the Nyquist frequency'):
        SteeringCompensator(SteeringCompensationConfig(**kwargs), 400.0)


def relative_run(seconds, gain_m, speed_mps, seed):
    """Force = F0 (1 + k a / v^2) on dry (mu 0.85) then ice (0.15) from half-way."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    steer = sosfilt(butter(2, 0.4, fs=FS, output='sos'), rng.normal(0.0, 14.0, n))
    level = np.where(np.arange(n) < n // 2, 0.85, 0.15) * 1500.0
    share = gain_m * steer / speed_mps**2
    force = level * (1.0 + share) + rng.normal(0.0, 15.0, n)
    return force, steer, level, share


RELATIVE = replace(CORE, model='relative', scale_time_constant_s=30.0,
                   gain_prior_curvature_std_per_m=1e-4, gate_relative=0.0)


def test_relative_model_learns_one_gain_for_both_surfaces():
    force, accel, level, share = relative_run(240.0, 20.0, 9.0, seed=7)
    assert 0.1 < np.std(share) < 0.3  # a strong steering term on both surfaces
    out = SteeringCompensator(RELATIVE, FS).process(
        force, accel, speed_mps=np.full(force.size, 9.0)
    )
    settled = slice(int(60 * FS), None)
    assert np.median(out.scale[settled]) == pytest.approx(20.0, rel=0.1)
    smooth = butter(2, 1.0, fs=FS, output='sos')
    compensated, measured = sosfiltfilt(smooth, out.force_n), sosfiltfilt(smooth, force)
    for surface in (slice(int(60 * FS), int(115 * FS)), slice(int(180 * FS), None)):
        error = np.abs(compensated[surface] - level[surface]) / level[surface]
        raw = np.abs(measured[surface] - level[surface]) / level[surface]
        # the steering share is removed on ice as on dry: the gain does not depend on mu
        assert np.median(error) < 0.2 * np.median(raw)


def test_relative_model_needs_the_speed_and_limits_the_correction():
    force, accel, _, _ = relative_run(5.0, 20.0, 9.0, seed=8)
    with pytest.raises(ValueError, match='needs speed_mps'):
        SteeringCompensator(RELATIVE, FS).process(force, accel)
    config = replace(RELATIVE, initial_gain_m=1000.0, gain_prior_curvature_std_per_m=1e3,
                     max_relative_correction=0.3)
    out = SteeringCompensator(config, FS).process(force, accel,
                                                  speed_mps=np.full(force.size, 9.0))
    ratio = force / out.force_n
    assert ratio.min() >= 0.7 - 1e-9 and ratio.max() <= 1.3 + 1e-9


def test_relative_gate_is_a_share_of_the_force():
    n = int(8 * FS)
    accel = np.zeros(n)
    accel[int(4 * FS) : int(5 * FS)] = 3.0
    speed = np.full(n, 9.0)
    config = replace(RELATIVE, initial_gain_m=20.0, gain_prior_curvature_std_per_m=1e3,
                     lpf_cutoff_hz=20.0, gate_relative=0.1)
    for level in (1275.0, 225.0):  # dry and ice: the share 20 * 3 / 81 = 0.74 both times
        out = SteeringCompensator(config, FS).process(
            np.full(n, level) * (1.0 + 20.0 * accel / 81.0), accel, speed_mps=speed
        )
        gated = np.flatnonzero(~out.good)
        assert 4.0 * FS <= gated[0] < 4.05 * FS
        assert 5.2 * FS < gated[-1] < 5.35 * FS


def test_cross_axis_removal_in_the_compensator_needs_the_vertical_axis():
    with pytest.raises(ValueError, match='needs vertical_accel'):
        SteeringCompensator(replace(CORE, cross_axis_removal=True), FS).process(
            np.ones(10), np.zeros(10)
        )

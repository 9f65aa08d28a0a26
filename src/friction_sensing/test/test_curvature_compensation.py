"""Steering compensation by the yaw rate (report §2.2): the demand r * v, kappa = r / v,
the accelerometer as the fallback, and nothing changed when no yaw rate is configured."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import butter, sosfilt

from friction_sensing.errors import ConfigError
from friction_sensing.pipeline import FLAG_NON_FINITE, FLAG_UNCOMPENSATED, SteeringStage
from friction_sensing.pipeline_config import PipelineConfig
from friction_sensing.steering_compensation import (
    SteeringCompensationConfig,
    SteeringCompensator,
)
from friction_sensing.steering_signals import SteeringSignals

from batch_checks import assert_split_invariant

FS = 400.0
SPEED = 9.0
GAIN_M = 20.0
ACCEL = SteeringCompensationConfig(lead_response_hz=0.0, regression_cutoff_hz=0.0,
                                   gate_force_n=0.0)
YAW = replace(ACCEL, curvature_source='yaw_rate')
RELATIVE_YAW = replace(YAW, model='relative', scale_time_constant_s=30.0,
                       gain_prior_curvature_std_per_m=1e-4, gate_relative=0.0)


def drive(seconds: float, seed: int):
    """Force = F0 (1 + k kappa) with kappa = r / v; the accelerometer reads v r plus a
    body sway the force does not see; the gyro reads r."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    yaw = sosfilt(butter(2, 0.4, fs=FS, output='sos'), rng.normal(0.0, 1.5, n))
    sway = sosfilt(butter(2, [0.1, 0.8], btype='band', fs=FS, output='sos'),
                   rng.normal(0.0, 8.0, n))
    level = 0.85 * 1500.0
    force = level * (1.0 + GAIN_M * yaw / SPEED) + rng.normal(0.0, 15.0, n)
    accel = SPEED * yaw + sway
    return force, accel, yaw, np.full(n, SPEED), level


def test_the_yaw_rate_path_removes_what_the_swaying_accelerometer_cannot():
    force, accel, yaw, speed, level = drive(240.0, seed=1)
    settled = slice(int(60 * FS), None)
    by_accel = SteeringCompensator(replace(RELATIVE_YAW, curvature_source='lateral_accel'),
                                   FS).process(force, accel, speed_mps=speed)
    by_yaw = SteeringCompensator(RELATIVE_YAW, FS).process(force, accel, speed_mps=speed,
                                                           yaw_rate=yaw)
    assert by_yaw.from_yaw[settled].all()
    assert not by_accel.from_yaw.any()
    assert np.median(by_yaw.scale[settled]) == pytest.approx(GAIN_M, rel=0.05)
    smooth = butter(2, 1.0, fs=FS, output='sos')
    yaw_error = np.std(sosfilt(smooth, by_yaw.force_n)[settled] - level)
    accel_error = np.std(sosfilt(smooth, by_accel.force_n)[settled] - level)
    assert yaw_error < 0.3 * accel_error


def test_the_demand_is_r_times_v_with_the_sign_of_a_left_acceleration():
    """REP-103: yaw positive about z up (left turn), lateral acceleration positive to the
    left: a yaw rate r at speed v gives the correction an accelerometer reading r v gives."""
    rng = np.random.default_rng(2)
    n = 2000
    yaw = 0.05 + 0.01 * rng.standard_normal(n)  # turning left
    speed = np.full(n, 8.0)
    force = np.full(n, 1000.0)
    good = np.ones(n, dtype=bool)
    from_accel = SteeringSignals(ACCEL, FS, 8).process(force, speed * yaw, None, speed, good,
                                                       None, None)
    from_yaw = SteeringSignals(YAW, FS, 8).process(force, np.zeros(n), None, speed, good,
                                                   None, None, yaw, None)
    assert from_yaw.from_yaw.all() and from_accel.from_yaw is None
    np.testing.assert_allclose(from_yaw.correction, from_accel.correction, rtol=1e-12)
    assert (from_yaw.correction[100:] > 0).all()


def test_kappa_is_r_over_v_and_the_speed_floor_guards_v_to_zero():
    n = 800
    yaw = np.full(n, 0.1)
    good = np.ones(n, dtype=bool)
    speed = np.r_[np.full(400, 10.0), np.linspace(1.0, 0.0, 400)]
    signals = SteeringSignals(RELATIVE_YAW, FS, 8).process(
        np.full(n, 1000.0), np.zeros(n), None, speed, good, None, None, yaw, None)
    kappa = signals.correction
    assert np.isfinite(kappa).all()
    assert kappa[399] == pytest.approx(0.1 / 10.0, rel=1e-3)  # r / v above the floor
    floor = RELATIVE_YAW.min_speed_mps
    # below the floor kappa = r v / v_min^2: it goes to 0 with v (low-passed), never to inf
    assert np.abs(kappa[400:]).max() <= 0.1 * 10.0 / floor**2 + 1e-9
    assert abs(kappa[-1]) < 0.1 / floor


@pytest.mark.parametrize('missing', ['none', 'nan', 'speed'])
def test_without_a_usable_yaw_rate_the_output_is_the_accelerometers(missing):
    force, accel, yaw, speed, _ = drive(30.0, seed=3)
    expected = SteeringCompensator(ACCEL, FS).process(force, accel, speed_mps=speed)
    if missing == 'none':
        yaw = None
    elif missing == 'nan':
        yaw = np.full(force.size, np.nan)
    else:
        speed = speed.copy()
        speed[:] = np.nan
        expected = SteeringCompensator(ACCEL, FS).process(force, accel, speed_mps=speed)
    out = SteeringCompensator(YAW, FS).process(force, accel, speed_mps=speed, yaw_rate=yaw)
    for field in ('force_n', 'good', 'lag_samples', 'scale'):
        np.testing.assert_array_equal(getattr(out, field), getattr(expected, field))
    assert not out.from_yaw.any()


def test_a_stale_stretch_falls_back_and_the_yaw_rate_returns_after_it():
    force, accel, yaw, speed, _ = drive(20.0, seed=4)
    good = np.ones(force.size, dtype=bool)
    stale = slice(int(8 * FS), int(12 * FS))
    good[stale] = False
    out = SteeringCompensator(YAW, FS).process(force, accel, speed_mps=speed, yaw_rate=yaw,
                                               yaw_good=good)
    lag_max = int(YAW.lag_max_s * FS)
    assert not out.from_yaw[stale.start + lag_max:stale.stop].any()
    assert out.from_yaw[:stale.start].all()
    assert out.from_yaw[stale.stop + lag_max:].all()
    assert np.isfinite(out.force_n).all()


def test_a_configured_accelerometer_ignores_a_given_yaw_rate_exactly():
    force, accel, yaw, speed, _ = drive(20.0, seed=5)
    config = PipelineConfig()
    assert config.steering.curvature_source == 'lateral_accel'
    vertical = np.zeros(force.size)
    with_yaw = SteeringStage(config).process(force, accel, vertical, speed, None, yaw)
    without = SteeringStage(config).process(force, accel, vertical, speed, None)
    for a, b in zip(with_yaw, without, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_usable_yaw_rate_compensates_where_the_accelerometer_is_not():
    force, accel, yaw, speed, _ = drive(10.0, seed=6)
    config = replace(PipelineConfig(), steering=YAW)
    accel = accel.copy()
    accel[2000:2400] = np.nan  # the accelerometer channel lost, the force good
    stage = SteeringStage(config)
    _, flags = stage.process(force, accel, np.zeros(force.size), speed, None, yaw)
    assert stage.yaw_samples == stage.samples == force.size
    assert not (flags & FLAG_UNCOMPENSATED).any()
    _, accel_only = SteeringStage(replace(config, steering=ACCEL)).process(
        force, accel, np.zeros(force.size), speed, None)
    assert (accel_only[2000:2400] & FLAG_UNCOMPENSATED).all()
    flagged = np.zeros(force.size, np.uint8)
    flagged[100:200] = FLAG_NON_FINITE  # flags make the speed unusable too: no yaw there
    stage = SteeringStage(config)
    stage.process(force, accel, np.zeros(force.size), speed, flagged, yaw)
    assert stage.yaw_samples < stage.samples


class _YawCompensator:
    """SteeringCompensator.process with positional force, accel, speed and yaw rate."""

    def __init__(self) -> None:
        self._compensator = SteeringCompensator(RELATIVE_YAW, FS)

    def process(self, force, accel, speed, yaw):
        return self._compensator.process(force, accel, speed_mps=speed, yaw_rate=yaw)


@pytest.mark.parametrize('cuts', [[1], [997, 1000, 3001], list(range(400, 8000, 400))])
def test_the_yaw_rate_path_is_batch_split_invariant(cuts):
    force, accel, yaw, speed, _ = drive(20.0, seed=7)
    yaw[3000:3500] = np.nan
    assert_split_invariant(_YawCompensator, [force, accel, speed, yaw], cuts)


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'curvature_source': 'gyro'}, 'unknown steering.curvature_source'),
    ({'yaw_rate_max_age_s': 0.0}, 'yaw_rate_max_age_s must be > 0'),
    ({'yaw_rate_max_age_s': 2.0}, 'must be at most 1.0'),
])
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SteeringCompensationConfig(**kwargs)

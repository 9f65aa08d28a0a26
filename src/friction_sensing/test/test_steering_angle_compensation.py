"""Steering compensation by the steering wheel angle (report §2.2): the kinematic bicycle
model's curvature, its sign (REP-103), the accelerometer as the fallback, and nothing
changed when the steering angle is not the configured source."""

from dataclasses import replace

import numpy as np
import pytest

from friction_sensing.errors import ConfigError
from friction_sensing.kinematic_steering import path_curvature
from friction_sensing.pipeline import SteeringStage
from friction_sensing.pipeline_config import PipelineConfig
from friction_sensing.steering_config import SteeringCompensationConfig

FS = 400.0
SPEED = 9.0
RATIO = 18.0
WHEELBASE = 4.5
ACCEL = SteeringCompensationConfig(lead_response_hz=0.0, regression_cutoff_hz=0.0,
                                   gate_force_n=0.0)
ANGLE = replace(ACCEL, curvature_source='steering_angle', steering_ratio=RATIO,
                wheelbase_m=WHEELBASE)


def drive(seconds: float, seed: int):
    """Force = F0 (1 + 20 kappa) on a weaving path; the driver's steering wheel angle
    ratio * atan(L kappa) (positive left); the accelerometer reads v^2 kappa plus sway."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    curvature = 0.01 * np.sin(2 * np.pi * 0.2 * t)
    angle = RATIO * np.arctan(WHEELBASE * curvature)
    force = 1275.0 * (1.0 + 20.0 * curvature) + rng.normal(0.0, 15.0, n)
    accel = SPEED**2 * curvature + rng.normal(0.0, 0.4, n)
    return force, accel, angle, np.full(n, SPEED), curvature


def run(config: SteeringCompensationConfig, force, accel, speed, **signals):
    stage = SteeringStage(replace(PipelineConfig(), steering=config))
    out = stage.process(force, accel, np.zeros(force.size), speed, None, **signals)
    return out, stage


def test_the_curvature_is_the_kinematic_bicycle_models():
    angle = np.array([0.0, 0.02, -0.02, 3.0, np.nan])
    kappa = path_curvature(angle, 20.0, 5.0)
    np.testing.assert_allclose(kappa[:4], np.tan(angle[:4] / 20.0) / 5.0, rtol=1e-15)
    assert kappa[1] == pytest.approx(0.02 / (20.0 * 5.0), rel=1e-6)  # small angle
    assert kappa[1] > 0.0 > kappa[2]  # counter-clockwise (left) is positive, REP-103
    assert np.isnan(kappa[4])
    offset = path_curvature(np.array([0.1, 0.3]), 20.0, 5.0, offset_rad=0.1)
    assert offset[0] == 0.0
    assert offset[1] == pytest.approx(np.tan(0.2 / 20.0) / 5.0, rel=1e-12)


def test_the_steering_angle_is_the_yaw_rate_path_with_r_equal_to_kappa_v():
    force, accel, angle, speed, _ = drive(20.0, seed=1)
    by_angle, angle_stage = run(ANGLE, force, accel, speed, steering_angle_rad=angle)
    kinematic = speed * np.tan(angle / RATIO) / WHEELBASE
    by_yaw, _ = run(replace(ANGLE, curvature_source='yaw_rate'), force, accel, speed,
                    yaw_rate_radps=kinematic)
    for a, b in zip(by_angle, by_yaw, strict=True):
        np.testing.assert_array_equal(a, b)
    assert angle_stage.yaw_samples == angle_stage.samples == force.size


def test_a_left_turn_corrects_like_an_accelerometer_reading_to_the_left():
    """REP-103: a counter-clockwise steering wheel angle turns left, where the lateral
    acceleration v^2 kappa is positive; the corrections agree, sign included."""
    force, _, angle, speed, _ = drive(60.0, seed=2)
    accel_exact = SPEED**2 * np.tan(angle / RATIO) / WHEELBASE
    assert (accel_exact[angle > 0.0] > 0.0).all()
    (by_angle, _), _ = run(ANGLE, force, np.zeros(force.size), speed,
                           steering_angle_rad=angle)
    (by_accel, _), _ = run(ACCEL, force, accel_exact, speed)
    np.testing.assert_allclose(by_angle, by_accel, rtol=1e-9)
    settled = slice(int(30 * FS), None)
    assert np.std(by_angle[settled] - 1275.0) < 0.3 * np.std(force[settled] - 1275.0)


@pytest.mark.parametrize('missing', ['none given', 'all nan', 'not good'])
def test_without_a_usable_steering_angle_the_output_is_the_accelerometers(missing):
    force, accel, angle, speed, _ = drive(20.0, seed=3)
    signals = {'steering_angle_rad': angle}
    if missing == 'none given':
        signals = {}
    elif missing == 'all nan':
        signals = {'steering_angle_rad': np.full(force.size, np.nan)}
    else:
        signals['yaw_good'] = np.zeros(force.size, bool)
    by_angle, stage = run(ANGLE, force, accel, speed, **signals)
    by_accel, _ = run(ACCEL, force, accel, speed)
    for a, b in zip(by_angle, by_accel, strict=True):
        np.testing.assert_array_equal(a, b)
    assert stage.yaw_samples == 0


def test_a_stale_stretch_falls_back_and_the_steering_angle_returns_after_it():
    force, accel, angle, speed, _ = drive(20.0, seed=4)
    angle[3000:3800] = np.nan
    _, stage = run(ANGLE, force, accel, speed, steering_angle_rad=angle)
    lag_max = int(ANGLE.lag_max_s * FS)
    assert force.size - 800 - lag_max <= stage.yaw_samples <= force.size - 800 + lag_max


@pytest.mark.parametrize('source', ['lateral_accel', 'yaw_rate'])
def test_another_configured_source_ignores_a_given_steering_angle_exactly(source):
    force, accel, angle, speed, curvature = drive(20.0, seed=5)
    config = replace(PipelineConfig().steering, curvature_source=source)
    yaw = speed * curvature
    with_angle, _ = run(config, force, accel, speed, yaw_rate_radps=yaw,
                        steering_angle_rad=angle)
    without, _ = run(config, force, accel, speed, yaw_rate_radps=yaw)
    for a, b in zip(with_angle, without, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'steering_ratio': 4.0}, r'steering_ratio must be in \[5.0, 40.0\]'),
    ({'steering_ratio': 41.0}, 'steering_ratio must be in'),
    ({'wheelbase_m': 1.5}, r'wheelbase_m must be in \[2.0, 10.0\]'),
    ({'wheelbase_m': float('nan')}, 'wheelbase_m'),
    ({'steering_angle_offset_rad': 1.5}, 'steering_angle_offset_rad must be in'),
    ({'steering_angle_max_age_s': 0.0}, 'steering_angle_max_age_s must be > 0'),
    ({'steering_angle_max_age_s': 1.5}, 'must be at most 1.0'),
])
def test_config_validation(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SteeringCompensationConfig(**kwargs)


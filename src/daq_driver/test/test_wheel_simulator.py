"""Physics of the friction-wheel simulator against the report (chapters 1–2)."""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy import signal, stats

from daq_driver.scenario import load_scenario, parse_scenario, resolve_scenario
from daq_driver.wheel_simulator import SimBatch, WheelSimulator, simulate
from snowplow_runtime.units import mph_to_mps

FS = 400.0
SETTLE = 400  # first second: filters start from rest


def dry_drive(mph: float, duration_s: float = 30.0, seed: int = 1, **extra: Any) -> SimBatch:
    data = {
        "duration_s": duration_s,
        "speed_unit": "mph",
        "speed": {"constant": mph},
        "surfaces": [{"surface": "dry_asphalt"}],
        "seed": seed,
        **extra,
    }
    return simulate(parse_scenario(data))


def hann_mean(x: np.ndarray, m: int = 13) -> np.ndarray:
    """Arithmetic mean with a Hann window (§1.4.3 smoothing)."""
    w = np.hanning(m + 2)[1:-1]
    return np.convolve(x, w / w.sum(), mode="valid")


def shifted_corr(force: np.ndarray, accel: np.ndarray, p: int) -> float:
    """C_yf(p) of eq. 1.9 with the accelerometer shifted by p samples (eq. 1.8)."""
    n = len(force)
    return float(np.corrcoef(force[max(p, 0): n + min(p, 0)],
                             accel[max(-p, 0): n - max(p, 0)])[0, 1])


@pytest.mark.parametrize("mph", [20, 30, 40])
def test_dry_force_is_negatively_skewed(mph: int) -> None:
    # §1.3.2: the tail below the mean is longer (transient normal forces of the bounce)
    force = dry_drive(mph).lateral_force_n[SETTLE:]
    assert stats.skew(force) < -0.15


def test_force_noise_energy_above_1hz_is_mainly_between_10_and_20hz() -> None:
    # Fig. 1.4
    force = dry_drive(30).lateral_force_n[SETTLE:]
    freq, psd = signal.welch(force, fs=FS, nperseg=2048)
    fraction = psd[(freq >= 10) & (freq <= 20)].sum() / psd[freq > 1].sum()
    assert fraction > 0.65


def test_correlation_rises_after_hann_smoothing_and_best_shift() -> None:
    # eq. 1.8-1.10, Fig. 1.8: force and vertical acceleration are inversely correlated;
    # smoothing both and choosing the best shift in P = {-3..3} raises |C| clearly.
    batch = dry_drive(30)
    force = batch.lateral_force_n[SETTLE:]
    accel = batch.vertical_accel_mps2[SETTLE:]
    raw = shifted_corr(force, accel, 0)
    smooth_f, smooth_a = hann_mean(force), hann_mean(accel)
    by_shift = {p: shifted_corr(smooth_f, smooth_a, p) for p in range(-3, 4)}
    best = min(by_shift, key=by_shift.__getitem__)  # most negative: inverse correlation
    assert raw < 0 and by_shift[best] < 0
    assert -by_shift[best] - (-raw) > 0.25
    assert -raw < 0.6  # raw signals alone are not correlated enough (§1.4.3)
    assert best in (1, 2, 3)  # the force lags the accelerometer by a few samples
    assert -by_shift[best] > -by_shift[-3] + 0.2  # a real peak, not an edge


def test_mean_falls_as_variance_rises() -> None:
    # §1.3.2: over short windows the absolute mean decreases when the variance increases
    force = dry_drive(30, duration_s=60).lateral_force_n[SETTLE:]
    windows = force[: len(force) // 200 * 200].reshape(-1, 200)
    assert np.corrcoef(windows.mean(axis=1), windows.std(axis=1))[0, 1] < -0.4


def test_noise_variance_rises_with_speed() -> None:
    # §2.3.2
    std = [dry_drive(mph).lateral_force_n[SETTLE:].std() for mph in (10, 30, 50)]
    assert std[0] * 1.3 < std[1] and std[1] * 1.1 < std[2]


def test_mean_force_follows_eq_1_1() -> None:
    # F_lat ~ mu F_N: the dry mean is mu * 1500 N less the bounce losses (<= 25 %)
    batch = dry_drive(30)
    ratio = batch.lateral_force_n[SETTLE:].mean() / (0.85 * 1500.0)
    assert 0.75 < ratio < 0.97
    assert np.all(batch.normal_force_n >= 0.0)


def test_standstill_is_quiet() -> None:
    # no road excitation without motion: only the load-cell noise remains
    batch = simulate(load_scenario(resolve_scenario("accel_brake_30mph")))
    still = batch.speed_mps == 0.0
    assert still.sum() > 4000
    assert batch.lateral_force_n[still].std() < 25.0
    assert abs(batch.lateral_force_n[still].mean() - 0.85 * 1500.0) < 5.0


RICH_SCENARIO = {
    "duration_s": 12,
    "seed": 5,
    "speed": {"points": [[0, 8], [6, 14], [12, 12]]},
    "surfaces": [
        {"surface": "dry_asphalt", "length_m": 40},
        {"surface": "wet_asphalt_soft_ice_mix", "length_m": 20, "transition_m": 8},
        {"surface": "ice", "transition_m": 5},
    ],
    "manoeuvres": [
        {"type": "lane_change", "at_distance_m": 15, "duration_s": 3, "offset_m": 3.0},
        {"type": "lane_change", "at_time_s": 1.3, "duration_s": 1, "offset_m": -1,
         "repeat_every_s": 2.7},
        {"type": "speed_change", "at_distance_m": 30.5, "to_speed": 4, "rate_mps2": 3,
         "hold_s": 1.0},
        {"type": "curve", "at_distance_m": 50, "radius_m": -60, "length_m": 10,
         "transition_m": 5},
    ],
    "bumps": [{"at_distance_m": 20, "height_m": 0.03, "length_m": 0.4,
               "repeat_every_m": 7, "repeat_count": 4}],
}


@settings(max_examples=15, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=900), min_size=1, max_size=12))
def test_batches_concatenate_to_the_same_signal(sizes: list[int]) -> None:
    scenario = parse_scenario(RICH_SCENARIO)
    whole = WheelSimulator(scenario).next_batch(4800)
    sim = WheelSimulator(scenario)
    parts = [sim.next_batch(n) for n in sizes]
    parts.append(sim.next_batch(4800 - sum(len(p) for p in parts)))
    joined = SimBatch.concatenate(parts)
    for f in fields(SimBatch):
        assert np.array_equal(getattr(whole, f.name), getattr(joined, f.name)), f.name
    assert sim.finished and len(sim.next_batch(10)) == 0


def test_deterministic_for_a_seed() -> None:
    scenario = parse_scenario(RICH_SCENARIO)
    a, b = simulate(scenario), simulate(scenario, chunk_samples=333)
    c = simulate(scenario, seed=6)
    assert np.array_equal(a.lateral_force_n, b.lateral_force_n)
    assert np.array_equal(a.vertical_accel_mps2, b.vertical_accel_mps2)
    assert not np.allclose(a.lateral_force_n, c.lateral_force_n)
    assert np.array_equal(a.speed_mps, c.speed_mps)  # the seed changes noise, not the drive


def test_route_end_is_split_invariant() -> None:
    scenario = load_scenario(resolve_scenario("skid_pad_50mph"))
    whole, split = simulate(scenario, chunk_samples=100_000), simulate(scenario, chunk_samples=997)
    assert np.array_equal(whole.lateral_force_n, split.lateral_force_n)
    assert whole.position_m[-2] < 500.0 <= whole.position_m[-1]
    assert len(whole) == int(np.ceil(500.0 / mph_to_mps(50) * FS)) + 1


def lowpass(x: np.ndarray, hz: float = 1.0) -> np.ndarray:
    b, a = signal.butter(2, hz, fs=FS)
    return signal.filtfilt(b, a, x)


def test_curve_raises_force_and_lateral_acceleration() -> None:
    # §2.2: steering changes the slip angle, hence the force, and the lateral acceleration.
    # Paired runs (same seed and speed, so the same road noise) isolate the curve's effect.
    v = mph_to_mps(30)
    radius = 200.0
    curve = {"type": "curve", "at_distance_m": 300, "radius_m": radius, "length_m": 250,
             "transition_m": 30}
    with_curve = dry_drive(30, duration_s=60, manoeuvres=[curve])
    straight = dry_drive(30, duration_s=60)
    x = with_curve.position_m
    arc = (x > 340) & (x < 560)
    before = x < 299
    assert np.array_equal(with_curve.lateral_force_n[before], straight.lateral_force_n[before])
    ratio = with_curve.lateral_force_n[arc].mean() / straight.lateral_force_n[arc].mean()
    # 1 + slip_sensitivity * lever / (R * alpha), alpha = 5 deg
    assert ratio == pytest.approx(1 + 0.5 * 4.0 / (radius * np.radians(5)), abs=0.02)
    assert with_curve.lateral_accel_mps2[arc].mean() == pytest.approx(v * v / radius, rel=0.1)
    assert abs(straight.lateral_accel_mps2[arc].mean()) < 0.1


def test_the_gyro_reads_the_path_yaw_rate_and_the_accelerometer_the_body_roll() -> None:
    # §2.2 with a yaw-rate sensor: r = v / R in a steady curve (positive radius: a left
    # curve, REP-103); the body roll tilts the accelerometer by g * roll, not the gyro.
    v = mph_to_mps(30)
    radius = 200.0
    curve = {"type": "curve", "at_distance_m": 300, "radius_m": radius, "length_m": 250,
             "transition_m": 30}
    roll = 0.009
    flat = dry_drive(30, duration_s=60, manoeuvres=[curve])
    rolling = dry_drive(30, duration_s=60, manoeuvres=[curve],
                        truck={"roll_gradient_rad_per_mps2": roll})
    arc = (flat.position_m > 340) & (flat.position_m < 560)
    assert flat.yaw_rate_radps[arc].mean() == pytest.approx(v / radius, rel=0.02)
    assert flat.yaw_rate_radps[: int(10 * FS)].std() == pytest.approx(0.002, rel=0.1)
    assert np.array_equal(rolling.yaw_rate_radps, flat.yaw_rate_radps)
    assert np.array_equal(rolling.lateral_force_n, flat.lateral_force_n)
    extra = (rolling.lateral_accel_mps2 - flat.lateral_accel_mps2)[arc].mean()
    assert extra == pytest.approx(9.80665 * roll * v * v / radius, rel=0.02)


def test_the_steering_wheel_follows_the_path_through_the_kinematic_bicycle_model() -> None:
    # delta_sw = ratio * atan(L / R) in a steady left curve (counter-clockwise: positive),
    # on the J1939 step; straight ahead it reads 0; roll and the gyro do not reach it.
    curve = {"type": "curve", "at_distance_m": 300, "radius_m": 200.0, "length_m": 250,
             "transition_m": 30}
    sim = dry_drive(30, duration_s=60, manoeuvres=[curve],
                    truck={"wheelbase_m": 6.0, "steering_ratio": 18.0})
    rolling = dry_drive(30, duration_s=60, manoeuvres=[curve],
                        truck={"wheelbase_m": 6.0, "steering_ratio": 18.0,
                               "roll_gradient_rad_per_mps2": 0.009})
    arc = (sim.position_m > 340) & (sim.position_m < 560)
    angle = sim.steering_wheel_angle_rad
    assert angle[arc] == pytest.approx(18.0 * np.arctan(6.0 / 200.0), abs=1 / 2048)
    assert (angle[: int(10 * FS)] == 0.0).all()
    np.testing.assert_array_equal(np.round(angle * 1024), angle * 1024)
    assert np.array_equal(rolling.steering_wheel_angle_rad, angle)


def test_body_roll_overshoots_in_a_lane_change_where_the_yaw_rate_does_not() -> None:
    lane_change = {"type": "lane_change", "at_time_s": 5, "duration_s": 3, "offset_m": 3.6}
    kwargs = {"duration_s": 12, "manoeuvres": [lane_change]}
    flat = dry_drive(20, **kwargs, truck={"gyro_noise_std_radps": 0.0})
    rolling = dry_drive(20, **kwargs, truck={"gyro_noise_std_radps": 0.0,
                                             "roll_gradient_rad_per_mps2": 0.009,
                                             "roll_damping": 0.2})
    sway = rolling.lateral_accel_mps2 - flat.lateral_accel_mps2
    after = slice(int(8.5 * FS), int(10 * FS))  # the lane change is over: a_y = 0, r = 0
    assert np.abs(sway[after]).max() > 0.01
    assert np.abs(rolling.yaw_rate_radps[after]).max() < 1e-3


def test_lane_change_lateral_accel_lags_force() -> None:
    # §2.2: the filtered accelerometer signal must be shifted to match the force
    lane_change = {"type": "lane_change", "at_time_s": 10, "duration_s": 4, "offset_m": 3.6,
                   "repeat_every_s": 10}
    steered = dry_drive(30, duration_s=40, manoeuvres=[lane_change])
    straight = dry_drive(30, duration_s=40)
    force_change = steered.lateral_force_n - straight.lateral_force_n
    assert np.abs(force_change[: int(10 * FS)]).max() == 0.0
    force = lowpass(force_change)
    accel = steered.lateral_accel_mps2 - straight.lateral_accel_mps2
    lags = np.arange(0, 200)
    xcorr = [np.dot(force[: len(force) - k], accel[k:]) for k in lags]
    lag_s = lags[int(np.argmax(xcorr))] / FS
    assert 0.1 < lag_s < 0.3
    assert np.abs(accel).max() == pytest.approx(2 * np.pi * 3.6 / 16, rel=0.05)  # 2 pi W/T^2
    assert np.abs(force).max() > 0.1 * 0.85 * 1500


def test_braking_changes_speed_but_not_force() -> None:
    # §2.3.1, Fig. 2.3: the load cell sees no longitudinal force. On an ideally smooth
    # road, so that the speed-dependent road noise (§2.3.2) cannot move the mean.
    batch = dry_drive(30, duration_s=60, roughness=0.0, manoeuvres=[
        {"type": "speed_change", "at_time_s": 25, "to_speed": 15, "rate_mps2": 1.5,
         "hold_s": 20}])
    t = batch.time_s
    before = (t > 5) & (t < 25)
    braking = (t > 25.1) & (t < 29.3)
    slow = (t > 32) & (t < 44)
    assert batch.speed_mps[slow] == pytest.approx(mph_to_mps(15), abs=1e-9)
    assert np.all(np.diff(batch.speed_mps[braking]) < 0)
    force = batch.lateral_force_n
    for phase in (braking, slow):
        assert force[phase].mean() == pytest.approx(force[before].mean(), rel=0.003)
    assert abs(batch.lateral_accel_mps2[slow].mean()) < 0.01


def test_skid_pad_transition_is_gradual() -> None:
    # §2.3.2: dry -> mixed wet asphalt/soft ice -> ice, not abrupt
    batch = simulate(load_scenario(resolve_scenario("skid_pad_30mph")))
    x, mu = batch.position_m, batch.mu_true
    assert batch.position_m[-1] == pytest.approx(500, abs=0.1)
    zone = (x >= 330) & (x <= 395)
    assert np.all(np.diff(mu[zone]) <= 1e-12)
    assert len(np.unique(np.round(mu[zone], 3))) > 50  # many intermediate values
    assert mu[x < 330].min() == pytest.approx(0.85)
    assert mu[x > 395].max() == pytest.approx(0.15)
    smooth = lowpass(batch.lateral_force_n, 0.5)
    dry, ice = smooth[(x > 200) & (x < 320)].mean(), smooth[(x > 410) & (x < 430)].mean()
    mid = smooth[(x > 350) & (x < 370)].mean()
    assert ice + 0.2 * (dry - ice) < mid < dry - 0.2 * (dry - ice)


def test_bump_makes_the_wheel_lose_contact() -> None:
    batch = dry_drive(30, duration_s=10, roughness=0.0, bumps=[
        {"at_distance_m": 60, "height_m": 0.04, "length_m": 0.5}])
    x = batch.position_m
    near = (x > 59) & (x < 66)
    assert np.any(batch.normal_force_n[near] == 0.0)
    assert not np.any(batch.normal_force_n[x < 59] == 0.0)
    dip = batch.lateral_force_n[near].min()
    assert dip < 0.2 * 0.85 * 1500


def test_ice_force_noise_is_proportional_to_mu_but_accel_is_not() -> None:
    # §2.3.2: on ice only a small part of the vertical oscillation reaches the force
    dry = dry_drive(30, seed=2)
    ice = simulate(parse_scenario({"duration_s": 30, "seed": 2, "speed_unit": "mph",
                                   "speed": {"constant": 30}, "surfaces": [{"surface": "ice"}]}))
    force_ratio = ice.lateral_force_n[SETTLE:].std() / dry.lateral_force_n[SETTLE:].std()
    accel_ratio = ice.vertical_accel_mps2[SETTLE:].std() / dry.vertical_accel_mps2[SETTLE:].std()
    assert force_ratio == pytest.approx(0.15 / 0.85, rel=0.25)
    assert accel_ratio == pytest.approx(1.0, abs=1e-9)

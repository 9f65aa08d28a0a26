"""The family of simulated worlds: reproducible draws within the ranges, the nominal world
is today's simulator, the split is disjoint, and the drawn quantities act as documented."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from daq_driver.scenario import load_scenario, parse_scenario, resolve_scenario
from daq_driver.wheel_simulator import WheelParameters, simulate
from daq_driver.world_family import (
    ISO_CLASS_BOUNDS_M3,
    NOMINAL_WORLD,
    RUNS_PER_WORLD,
    World,
    WorldRanges,
    draw_world,
    world,
    world_seed,
)

RANGES = WorldRanges()
NOMINAL = WheelParameters()


def within(value: float, bounds: tuple[float, float]) -> bool:
    return bounds[0] <= value <= bounds[1]


def straight(duration_s: float = 6.0, mph: float = 30.0, **extra: object):
    return parse_scenario({
        "duration_s": duration_s, "speed_unit": "mph", "speed": {"constant": mph},
        "surfaces": [{"surface": "dry_asphalt"}], "seed": 3, **extra,
    })


def test_draws_are_reproducible_from_the_seed() -> None:
    assert world("held_out", 7) == world("held_out", 7)
    a = draw_world(np.random.default_rng(42))
    b = draw_world(np.random.default_rng(42))
    assert a == b
    assert draw_world(np.random.default_rng(43)) != a


@pytest.mark.parametrize("split", ["train", "held_out"])
def test_draws_lie_within_the_ranges(split: str) -> None:
    classes = []
    for index in range(30):
        w = world(split, index)
        p = w.params
        classes.append(w.roughness_class)
        assert within(w.roughness_gd_m3, ISO_CLASS_BOUNDS_M3[w.roughness_class])
        assert within(w.preload_n, RANGES.preload_n)
        for name, scale in (("wheel_mass_kg", RANGES.wheel_mass_scale),
                            ("tyre_stiffness_n_per_m", RANGES.tyre_stiffness_scale),
                            ("damping_ratio", RANGES.damping_scale),
                            ("slip_sensitivity", RANGES.cornering_stiffness_scale)):
            assert within(getattr(p, name) / getattr(NOMINAL, name), scale), name
        assert within(p.relaxation_length_m, RANGES.relaxation_length_m)
        assert within(p.slip_saturation, RANGES.slip_saturation)
        assert within(p.lateral_inertia_mass_kg, RANGES.lateral_inertia_mass_kg)
        assert within(p.force_noise_std_n, RANGES.force_noise_std_n)
        assert within(p.accel_noise_std_mps2, RANGES.accel_noise_std_mps2)
        assert within(p.lateral_accel_bias_mps2, RANGES.accel_bias_mps2)
        assert within(p.vertical_accel_bias_mps2, RANGES.accel_bias_mps2)
        assert within(p.accel_cross_axis, RANGES.accel_cross_axis)
        assert within(p.rough_patch_gd_m3, ISO_CLASS_BOUNDS_M3["D"])
        if p.rough_patch_every_m:
            share = p.rough_patch_length_m / p.rough_patch_every_m
            assert within(share, RANGES.class_d_share)
            assert within(p.rough_patch_length_m, RANGES.class_d_patch_length_m)
        pothole, joint, heave = w.bumps
        assert within(-pothole.height_m, RANGES.pothole_depth_m)
        assert within(abs(joint.height_m), RANGES.joint_height_m)
        assert within(heave.height_m, RANGES.frost_heave_height_m)
        assert within(heave.length_m, RANGES.frost_heave_length_m)
        assert within(pothole.repeat_every_m, RANGES.pothole_every_m)
    assert classes[:6] == ["A", "B", "C", "A", "B", "C"]  # stratified by index


def test_train_and_held_out_are_disjoint() -> None:
    n = 2000
    train = {world_seed("train", i) for i in range(n)}
    held = {world_seed("held_out", i) for i in range(n)}
    assert len(train) == len(held) == n and not train & held
    runs = {world("train", i).run_seed(r) for i in range(3) for r in (0, RUNS_PER_WORLD - 1)}
    held_runs = {world("held_out", i).run_seed(r) for i in range(3) for r in (0, 999)}
    assert not runs & held_runs
    assert world("train", 0).params != world("held_out", 0).params
    with pytest.raises(ValueError, match="split"):
        world_seed("test", 0)
    with pytest.raises(ValueError, match="index"):
        world_seed("train", -1)


@pytest.mark.parametrize("name", ["long_dry_drive", "skid_pad_30mph", "icy_road_steering"])
def test_the_nominal_world_is_todays_simulator(name: str) -> None:
    sc = load_scenario(resolve_scenario(name))
    assert NOMINAL_WORLD.apply(sc) == sc
    assert NOMINAL_WORLD.params == WheelParameters()
    short = sc.with_duration(3.0)
    a = simulate(NOMINAL_WORLD.apply(short), params=NOMINAL_WORLD.params)
    b = simulate(short)
    for field_name in ("lateral_force_n", "lateral_accel_mps2", "vertical_accel_mps2"):
        assert np.array_equal(getattr(a, field_name), getattr(b, field_name))


def test_apply_sets_road_and_preload_and_keeps_the_scenarios_bumps() -> None:
    w = world("train", 2)
    sc = load_scenario(resolve_scenario("long_dry_drive"))
    drawn = w.apply(sc)
    assert drawn.roughness_gd_m3 == w.roughness_gd_m3
    assert drawn.normal_force_n == w.preload_n
    assert drawn.bumps == sc.bumps + w.bumps


def test_accelerometer_bias_shifts_both_channels_exactly() -> None:
    sc = straight()
    biased = replace(NOMINAL, lateral_accel_bias_mps2=0.2, vertical_accel_bias_mps2=-0.1)
    a, b = simulate(sc), simulate(sc, params=biased)
    assert np.allclose(b.lateral_accel_mps2 - a.lateral_accel_mps2, 0.2)
    assert np.allclose(b.vertical_accel_mps2 - a.vertical_accel_mps2, -0.1)
    assert np.array_equal(a.lateral_force_n, b.lateral_force_n)


def test_arm_inertial_load_adds_m_ay_in_a_curve() -> None:
    curve = {"type": "curve", "at_distance_m": 0, "radius_m": 100.0, "length_m": 500.0}
    sc = straight(duration_s=8.0, mph=20.0, manoeuvres=[curve])
    mass = 30.0
    a = simulate(sc)
    b = simulate(sc, params=replace(NOMINAL, lateral_inertia_mass_kg=mass))
    v = sc.speed.speeds_mps[0]
    extra = (b.lateral_force_n - a.lateral_force_n)[400:]
    assert np.allclose(extra, mass * v * v / 100.0, rtol=1e-6)


def test_saturating_slip_curve_gives_less_force_in_a_curve() -> None:
    curve = {"type": "curve", "at_distance_m": 0, "radius_m": 60.0, "length_m": 500.0}
    sc = straight(duration_s=8.0, mph=20.0, manoeuvres=[curve])
    linear = simulate(sc).lateral_force_n[800:].mean()
    saturating = simulate(sc, params=replace(NOMINAL, slip_saturation=1.5)).lateral_force_n
    straight_force = simulate(straight(duration_s=8.0, mph=20.0)).lateral_force_n[800:].mean()
    assert straight_force < saturating[800:].mean() < linear


def test_class_d_patches_shake_the_wheel_only_inside_them() -> None:
    sc = straight(duration_s=10.0)  # 134 m at 30 mph
    patched = replace(NOMINAL, rough_patch_every_m=1000.0, rough_patch_start_m=60.0,
                      rough_patch_length_m=40.0, rough_patch_gd_m3=1024e-6)
    a, b = simulate(sc), simulate(sc, params=patched)
    inside = (b.position_m > 65.0) & (b.position_m < 95.0)
    before = b.position_m < 55.0
    assert np.array_equal(a.normal_force_n[before], b.normal_force_n[before])
    assert np.std(b.normal_force_n[inside]) > 1.5 * np.std(a.normal_force_n[inside])


def test_unknown_roughness_class_is_refused() -> None:
    with pytest.raises(ValueError, match="ISO 8608"):
        draw_world(np.random.default_rng(0), roughness_class="E")


def test_world_run_seed_is_bounded() -> None:
    w: World = world("train", 0)
    with pytest.raises(ValueError, match="run"):
        w.run_seed(RUNS_PER_WORLD)

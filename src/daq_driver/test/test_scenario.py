"""Scenario schema, validation errors and the shipped scenario files."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from daq_driver.errors import ScenarioError
from daq_driver.scenario import (
    ROUGHNESS_LEVELS_M3,
    default_scenario_dirs,
    load_scenario,
    parse_scenario,
    resolve_scenario,
)
from daq_driver.scenario_model import TruckResponse
from daq_driver.wheel_simulator import WheelSimulator
from snowplow_runtime.units import mph_to_mps

SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"

BASE: dict[str, Any] = {
    "duration_s": 10,
    "speed_unit": "mph",
    "speed": {"constant": 30},
    "surfaces": [
        {"surface": "dry_asphalt", "length_m": 100},
        {"surface": "ice", "transition_m": 10},
    ],
    "manoeuvres": [
        {"type": "lane_change", "at_time_s": 2, "duration_s": 4, "offset_m": 3.6},
        {"type": "curve", "at_distance_m": 50, "radius_m": 300, "length_m": 40},
        {"type": "speed_change", "at_time_s": 5, "to_speed": 20, "rate_mps2": 2, "hold_s": 1},
    ],
    "bumps": [{"at_distance_m": 30, "height_m": 0.02, "length_m": 0.4}],
    "truck": {"roll_gradient_rad_per_mps2": 0.009},
}


def with_change(path: str, value: Any) -> dict[str, Any]:
    """BASE with one field replaced (``a.b[1].c``); value None deletes it."""
    data = copy.deepcopy(BASE)
    keys: list[Any] = []
    for part in path.split("."):
        name, _, index = part.partition("[")
        keys.append(name)
        if index:
            keys.append(int(index[:-1]))
    target = data
    for key in keys[:-1]:
        target = target[key]
    if value is None:
        del target[keys[-1]]
    else:
        target[keys[-1]] = value
    return data


def test_base_parses_to_si() -> None:
    sc = parse_scenario(BASE)
    assert sc.speed.speeds_mps == (pytest.approx(mph_to_mps(30)),)
    assert mph_to_mps(30) == pytest.approx(13.4112)
    assert sc.speed_changes[0].to_speed_mps == pytest.approx(8.9408)
    assert sc.surfaces[1].start_m == 100 and sc.surfaces[1].mu == 0.15
    assert sc.normal_force_n == 1500 and sc.sample_rate_hz == 400
    assert sc.roughness_gd_m3 == ROUGHNESS_LEVELS_M3["average"]
    assert sc.lane_changes[0].trigger.count == 1


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        ("duration_s", None, "exactly one of duration_s, route_length_m"),
        ("route_length_m", 100, "exactly one of duration_s, route_length_m"),
        ("duration_s", -1, "duration_s: must be > 0"),
        ("speed_unit", "kmh", "speed_unit"),
        ("speed", {"constant": -5}, "speed.constant: must be >= 0"),
        ("speed", {"constant": 5, "points": [[0, 1]]}, "exactly one of 'constant' or 'points'"),
        ("speed", {"points": [[0, 1], [0, 2]]}, "speed.points[1]: times must increase"),
        ("speed", {"points": [[0, "fast"]]}, "speed.points[0].speed: expected a number"),
        ("surfaces[1].surface", "lava", "surfaces[1].surface: unknown surface 'lava'"),
        ("surfaces[0].length_m", None, "surfaces[0].length_m: required"),
        ("surfaces[1].transition_m", 200, None),  # last segment has no length: allowed
        ("surfaces", [], "surfaces: needs at least one segment"),
        ("roughness", "bumpy", "roughness: unknown level 'bumpy'"),
        ("manoeuvres[0].at_distance_m", 3, "manoeuvres[0]: give exactly one of at_time_s"),
        ("manoeuvres[0].type", "donut", "manoeuvres[0].type: expected lane_change"),
        ("manoeuvres[0].duraton_s", 4, "manoeuvres[0]: unknown field(s) ['duraton_s']"),
        ("manoeuvres[0].offset_m", 0, "manoeuvres[0].offset_m: must not be zero"),
        ("manoeuvres[0].repeat_count", 3, "manoeuvres[0].repeat_count: needs repeat_every_s"),
        ("manoeuvres[0].repeat_every_m", 3, "use repeat_every_s with this trigger"),
        ("manoeuvres[1].at_time_s", 3, "manoeuvres[1].at_time_s: curves are placed by"),
        ("manoeuvres[1].radius_m", 5, "manoeuvres[1].radius_m: |radius| must be >= 10 m"),
        ("manoeuvres[1].repeat_every_m", 30, "manoeuvres[1].repeat_every_m: must exceed"),
        ("manoeuvres[2].rate_mps2", 0, "manoeuvres[2].rate_mps2: must be > 0"),
        ("bumps[0].height_m", "high", "bumps[0].height_m: expected a number"),
        ("bumps[0].length_m", None, "bumps[0].length_m: required field is missing"),
        ("seed", -3, "seed: expected a non-negative integer"),
        ("colour", "red", "scenario: unknown field(s) ['colour']"),
        ("truck", 3, "truck: expected a mapping"),
        ("truck.roll_hz", 0, "truck.roll_hz: must be > 0"),
        ("truck.roll_gradient_rad_per_mps2", -0.01, "truck.roll_gradient_rad_per_mps2: must"),
        ("truck.gyro_noise_std_radps", 0.0, None),
        ("truck.roll_mode", 1, "truck: unknown field(s) ['roll_mode']"),
    ],
)
def test_validation_errors_name_the_field(path: str, value: Any, message: str | None) -> None:
    data = with_change(path, value)
    if message is None:
        parse_scenario(data)
        return
    with pytest.raises(ScenarioError) as excinfo:
        parse_scenario(data)
    assert message in str(excinfo.value)


def test_transition_longer_than_segment_is_rejected() -> None:
    data = with_change("surfaces", [
        {"surface": "dry_asphalt", "length_m": 100},
        {"surface": "ice", "length_m": 5, "transition_m": 10},
        {"surface": "dry_asphalt"},
    ])
    with pytest.raises(ScenarioError, match=r"surfaces\[1\]\.transition_m: longer"):
        parse_scenario(data)


def test_route_that_never_ends_is_rejected() -> None:
    data = with_change("duration_s", None)
    data["route_length_m"] = 500
    data["speed"] = {"points": [[0, 10], [20, 0]]}
    with pytest.raises(ScenarioError, match="must end with a speed > 0"):
        parse_scenario(data)


def test_not_a_mapping_and_bad_yaml(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="expected a mapping"):
        parse_scenario([1, 2])
    bad = tmp_path / "bad.yaml"
    bad.write_text("speed: {constant: 3\n")
    with pytest.raises(ScenarioError, match=r"bad\.yaml: invalid YAML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="cannot read scenario"):
        load_scenario(tmp_path / "missing.yaml")


def test_every_shipped_scenario_loads_and_starts() -> None:
    files = sorted(SCENARIO_DIR.glob("*.yaml"))
    assert len(files) >= 11
    for path in files:
        sc = load_scenario(path)
        assert sc.name == path.stem
        batch = WheelSimulator(sc).next_batch(400)
        assert len(batch) == 400 and np.all(np.isfinite(batch.lateral_force_n))


@pytest.mark.parametrize("mph", [10, 20, 30, 40, 50])
def test_skid_pad_layout(mph: int) -> None:
    # §2.3.2: ~0.5 km, two thirds dry asphalt, wet asphalt/soft ice mixture, hard ice
    sc = load_scenario(resolve_scenario(f"skid_pad_{mph}mph"))
    assert sc.route_length_m == 500
    assert sc.speed.speeds_mps == (pytest.approx(mph_to_mps(mph)),)
    names = [s.surface for s in sc.surfaces]
    assert names == ["dry_asphalt", "wet_asphalt_soft_ice_mix", "ice"]
    assert sc.surfaces[1].start_m / sc.route_length_m == pytest.approx(2 / 3, abs=0.02)
    assert all(s.transition_m > 0 for s in sc.surfaces[1:])


def test_dry_ice_dry_has_a_100m_ice_stretch() -> None:
    sc = load_scenario(resolve_scenario("dry_ice_dry_30mph"))
    ice = [s for s in sc.surfaces if s.surface == "ice"]
    assert len(ice) == 1 and ice[0].length_m == pytest.approx(100, abs=10)
    assert sc.surfaces[-1].surface == "dry_asphalt"


def test_long_drive_keeps_its_events_when_run_longer() -> None:
    sc = load_scenario(resolve_scenario("long_dry_drive"))
    assert sc.duration_s >= 600
    longer = sc.with_duration(1200)
    sim = WheelSimulator(longer)
    assert sim.total_samples == 1200 * 400
    sim.next_batch(900 * 400)
    late = sim.next_batch(100 * 400)  # 900-1000 s, past the file's 600 s
    assert np.abs(late.lateral_accel_mps2).max() > 1.0  # lane changes at 920 and 965 s
    assert late.speed_mps.min() == pytest.approx(mph_to_mps(25))  # slowdown repeats at 940 s
    with pytest.raises(ScenarioError):
        sc.with_duration(0)


def test_resolve_by_name_and_unknown_name() -> None:
    found = resolve_scenario("wet_to_slush")  # from the source tree or the install
    assert found.name == "wet_to_slush.yaml" and found.parent in default_scenario_dirs()
    with pytest.raises(ScenarioError, match=r"not found; shipped: .*skid_pad_30mph"):
        resolve_scenario("moon_base")


def test_the_truck_response_defaults_to_no_body_roll() -> None:
    default = parse_scenario(with_change("truck", None)).truck
    assert default == TruckResponse() and default.roll_gradient_rad_per_mps2 == 0.0
    truck = parse_scenario({**BASE, "truck": {"roll_gradient_rad_per_mps2": 0.009,
                                              "yaw_response_hz": 5}}).truck
    assert truck == TruckResponse(roll_gradient_rad_per_mps2=0.009, yaw_response_hz=5.0)

"""Regression tests on short simulated runs (daq_driver simulator) with the defaults of
config/friction.yaml. Margins are stated against the values measured when the defaults
were chosen (bench/friction_benchmark.py; docs/design/friction_sensing.md has the full
tables)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.pipeline import FrictionPipeline

scenario_module = pytest.importorskip('daq_driver.scenario')
simulator_module = pytest.importorskip('daq_driver.wheel_simulator')

FS = 400.0
PARAMS = Path(__file__).resolve().parents[1] / 'config' / 'friction.yaml'
CONFIG = load_pipeline_config(PARAMS)


def scenario(name, mph=None, duration_s=None):
    sc = scenario_module.load_scenario(scenario_module.resolve_scenario(name))
    if mph is not None:
        speed = scenario_module.SpeedProfile((0.0,), (mph * 0.44704,))
        sc = replace(sc, speed=speed)
    return sc if duration_s is None else sc.with_duration(duration_s)


def run(sc, seed):
    sim = simulator_module.simulate(sc, seed=seed)
    pipeline = FrictionPipeline(CONFIG)
    parts = [
        pipeline.process(
            sim.lateral_force_n[s], sim.lateral_accel_mps2[s], sim.vertical_accel_mps2[s],
            sim.speed_mps[s],
        )
        for s in (slice(i, i + 400) for i in range(0, len(sim), 400))
    ]
    low = np.concatenate([p.low_friction for p in parts])
    return sim, low, [e for p in parts for e in p.events]


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_skid_pad_30mph_is_detected_within_300_ms_of_the_dry_mix_blend_midpoint(seed):
    # benchmark p95 196 ms from the midpoint of the 15 m dry -> mix blend (330-345 m,
    # true mu 0.625 there, 0.6 is crossed 0.83 m later)
    sim, low, events = run(scenario('skid_pad_30mph'), seed)
    middle = 337.5
    k_start = int(np.searchsorted(sim.position_m, 330.0))
    k_mid = int(np.searchsorted(sim.position_m, middle))
    k_low = int(np.argmax(low))
    assert low[:k_start].sum() == 0
    assert -0.1 <= (k_low - k_mid) / FS <= 0.3
    assert low[k_low:].all()  # and it stays low over the mix, the ice and its bumps
    [event] = events
    assert event.low_friction and event.index == k_low
    # the wheel crossing is placed in the transition, not after the decision
    assert -15.0 <= sim.position_m[event.change_index] - middle <= 5.0
    # the CUSUM decides on the falling ramp: the filtered mu is then near 0.6
    assert event.mu_before > 0.75 and event.mu_after < 0.7


def test_packed_snow_40mph_is_detected_within_500_ms():
    # benchmark p95 224 ms from the midpoint (true mu 0.6 there); this seed 452 ms
    sim, low, _ = run(scenario('dry_to_packed_snow', mph=40), 1)
    k_start = int(np.searchsorted(sim.position_m, 400.0))
    k_mid = int(np.searchsorted(sim.position_m, 412.5))
    assert low[:k_start].sum() == 0
    assert -0.3 <= (int(np.argmax(low)) - k_mid) / FS <= 0.5


@pytest.mark.parametrize('mph', [20, 30, 50])
def test_no_decision_in_two_minutes_of_rough_dry_road_with_manoeuvres(mph):
    # long_dry_drive: rough patches, a bump, lane changes at 20 s and 65 s, slow curve
    # approach; none of 9 runs (20/30/50 mph x seeds 0-2) decided low
    _, low, events = run(scenario('long_dry_drive', mph=mph, duration_s=120.0), 0)
    assert not low.any() and events == []


def test_icy_road_with_steering_is_low_at_once_and_never_flaps():
    # measured: low from 0.62 s, no switch back, over seeds 0-2
    _, low, events = run(scenario('icy_road_steering', duration_s=60.0), 0)
    assert int(np.argmax(low)) / FS <= 1.0
    assert low[int(np.argmax(low)) :].all()
    assert len(events) == 1 and events[0].low_friction

"""End to end: a simulated dry -> ice -> dry drive through every node to the relay output.

daq_node (sim source, real time) feeds the three friction nodes; roadwatch_node reads a
simulated RoadWatch sensor on a pty; controller_node and relay_node (sim backend) close
the loop. Where the material landed is computed in road coordinates from the recorded
sample stamps and speeds (scripts/graph_runner.py); the precise numbers per speed are
measured by src/applicator_control/bench/applicator_coverage.py.
"""

from __future__ import annotations

from pathlib import Path

from graph_runner import (
    GraphRun,
    Stretch,
    controller_defaults,
    run_graph,
    spreader_coverage,
    write_scenario,
)
import pytest

from snowplow_runtime.units import fahrenheit_to_celsius

SPEED_MPH = 30.0
ICE_M = 40.0
ROAD = (Stretch('dry_asphalt', 60.0), Stretch('ice', ICE_M), Stretch('dry_asphalt', 60.0))
MIN_COVERAGE = 0.90
MAX_WASTE = 0.15
"""At 30 mph the edges are late (L/V - response = 347 ms is less than the detector's
decision delay), so the relay runs on after the ice by (off delay + response) * V - L:
about 4.5 m, 10 % of the treated length, with a 0.6 s off delay."""


def drive(tmp_path: Path, pavement_f: float) -> tuple[GraphRun, Path]:
    """The drive (about 16 s with the lead-in) at `pavement_f`; every node must stop cleanly.

    Seed 3 is the shipped dry_ice_dry_30mph scenario's.
    """
    scenario = write_scenario(tmp_path / 'dry_ice_dry.yaml', SPEED_MPH, ROAD, seed=3)
    run = run_graph(scenario, pavement_f, tmp_path, timeout_s=40.0)
    failed = {name: out for name, (code, out) in run.exits.items() if code != 0}
    assert not failed, failed
    assert run.samples, 'no wheel samples recorded'
    sent_c = fahrenheit_to_celsius(pavement_f)
    assert run.pavement and all(abs(m.temperature - sent_c) < 0.03 for m in run.pavement)
    return run, scenario


def test_the_relay_treats_the_ice_as_it_passes_under_the_spreader(tmp_path):
    run, scenario = drive(tmp_path, pavement_f=10.0)
    config = controller_defaults()
    coverage = spreader_coverage(run, scenario, config['wheel_to_spreader_m'],
                                 config['response_s'], config['mu_on_below'])
    assert len(coverage.low_friction) == 1
    assert coverage.low_friction_m == pytest.approx(ICE_M, abs=2.0)
    assert coverage.treated, f'the relay never switched on: {run.controller_status}'
    detail = (f'treated {coverage.treated} of the low-friction road {coverage.low_friction}; '
              f'controller {run.controller_status}')
    assert coverage.coverage >= MIN_COVERAGE, detail
    assert coverage.waste <= MAX_WASTE, detail
    applied = [c for c in run.commands if c.apply]
    assert applied[0].material == 'winter_sand' and applied[0].rate_lb_per_lane_mile > 0
    assert not run.states[-1].applicator_on, 'the relay must be OFF at the end of the drive'
    assert run.states[-1].relay_output, 'OFF is the high level (active-low output)'


def test_nothing_is_spread_on_ice_at_20f(tmp_path):
    run, _ = drive(tmp_path, pavement_f=20.0)
    assert any(e.low_friction for e in run.events), 'the ice should still be detected'
    assert not any(s.applicator_on for s in run.states)
    assert not any(c.apply for c in run.commands)

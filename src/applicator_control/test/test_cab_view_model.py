"""The cab display's view model: bands, °F, staleness, the 500 m trend and the faults."""

from __future__ import annotations

import pytest

from applicator_control.cab_display.view_model import (
    CabViewModel,
    DisplayConfig,
    FleetHintView,
)


def drive(model: CabViewModel, seconds: float, mu: float, speed_mps: float = 10.0,
          t0: float = 0.0) -> float:
    t = t0
    for _ in range(round(seconds * 40)):
        t += 0.025
        model.on_estimate(t, mu, True, speed_mps, stamp=1.0e9 + t)
    return t


def test_friction_bands_and_temperatures_in_fahrenheit():
    model = CabViewModel()
    assert [model.band(mu) for mu in (0.1, 0.45, 0.7)] == ['red', 'yellow', 'green']
    t = drive(model, 1.0, 0.15)
    model.on_temperature('pavement', t, -12.2)
    model.on_temperature('air', t, 0.0)
    snap = model.snapshot(t)
    assert snap['friction']['band'] == 'red' and snap['friction']['mu'] == 0.15
    assert snap['pavement']['f'] == pytest.approx(10.04) and snap['air']['f'] == 32.0
    assert snap['speed_mph'] == pytest.approx(22.37, abs=0.01)
    model.on_estimate(t + 0.025, 0.9, False, 10.0, stamp=0.0)
    assert model.snapshot(t + 0.025)['friction']['band'] == 'none'


def test_the_trend_covers_the_last_500_m_and_ends_here():
    model = CabViewModel()
    t = drive(model, 40.0, 0.8)          # 400 m of dry road
    t = drive(model, 20.0, 0.2, t0=t)    # then 200 m of ice
    trend = model.snapshot(t)['trend']
    assert trend[0][0] >= -500.0 and trend[-1][0] == pytest.approx(0.0, abs=5.0)
    assert trend[0][0] == pytest.approx(-500.0, abs=5.0)
    assert {mu for d, mu in trend if d > -195.0} == {0.2}
    assert {mu for d, mu in trend if d < -205.0} == {0.8}
    assert len(trend) <= 500 / DisplayConfig().trend_step_m + 1


def test_values_go_stale_and_silent_diagnostics_become_faults():
    model = CabViewModel()
    t = drive(model, 1.0, 0.5)
    model.on_decision(t, 2, '')
    model.on_temperature('pavement', t, -10.0)
    model.on_diagnostic(t, 'roadwatch_node: link', 2, 'no frame for 4.0 s')
    model.on_diagnostic(t, 'filter_node: filter', 0, 'ok')
    fresh = model.snapshot(t + 0.5)
    assert not fresh['friction']['stale'] and not fresh['decision']['stale']
    assert fresh['decision']['text'] == 'LOW FRICTION'
    assert fresh['faults'] == [{'level': 'error',
                                'text': 'roadwatch_node: link: no frame for 4.0 s'}]
    later = model.snapshot(t + 3.0)
    assert later['friction']['stale'] and later['decision']['stale']
    assert not later['pavement']['stale']
    gone = model.snapshot(t + 6.0)['faults']
    assert {f['text'] for f in gone} == {'filter_node: filter: not reported for 6 s',
                                         'roadwatch_node: link: not reported for 6 s'}


def test_the_spot_length_counts_from_the_applicator_going_on():
    model = CabViewModel()
    t = drive(model, 1.0, 0.2)
    model.on_applicator(t, True, '', 1)
    t = drive(model, 2.0, 0.2, t0=t)
    assert model.snapshot(t)['spot_m'] == pytest.approx(20.0, abs=0.3)
    model.on_applicator(t, False, '', 0)
    assert model.snapshot(t)['spot_m'] is None
    model.on_material(t, {'winter_sand': 12.5})
    assert model.snapshot(t)['material']['totals'] == {'winter_sand': 12.5}


def test_the_fleet_hint_the_controller_sees_is_in_the_snapshot():
    model = CabViewModel()
    model.on_controller(1.0, 'automatic', False, False, 'start-up: off', 0.0)
    assert model.snapshot(1.0)['controller']['hint'] is None
    model.on_controller(2.0, 'automatic', True, True, 'spot treatment: fleet hint', 0.0,
                        FleetHintView('plow-9', 31.26, 4.04, True))
    snap = model.snapshot(2.5)['controller']
    assert snap['hint'] == {'truck': 'plow-9', 'age_s': 31.3, 'distance_m': 4.0,
                            'active': True}
    assert not snap['stale']

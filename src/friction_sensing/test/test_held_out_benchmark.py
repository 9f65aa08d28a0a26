"""The held-out benchmark's road constructions and targets (bench/held_out_benchmark.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
import sys

import pytest

pytest.importorskip('daq_driver.world_family')
_PATH = Path(__file__).resolve().parents[1] / 'bench' / 'held_out_benchmark.py'
_SPEC = importlib.util.spec_from_file_location('held_out_benchmark', _PATH)
bench = importlib.util.module_from_spec(_SPEC)
sys.modules.setdefault('held_out_benchmark', bench)  # dataclasses look it up
_saved_path = list(sys.path)
_SPEC.loader.exec_module(bench)
sys.path[:] = _saved_path  # the bench scripts put the source tree first


def test_delay_targets_are_l_over_v_minus_100_ms_and_l_over_v_at_10_mph() -> None:
    got = [round(bench.delay_target_ms(m)) for m in (10, 20, 30, 40, 50)]
    assert got == [1342, 571, 347, 236, 168]


def test_round_trip_mirrors_the_skid_pad_and_ends_on_dry() -> None:
    trip, back_start = bench.round_trip(bench.scenario('skid_pad_30mph'))
    names = [s.surface for s in trip.surfaces]
    assert names == ['dry_asphalt', 'wet_asphalt_soft_ice_mix', 'ice',
                     'wet_asphalt_soft_ice_mix', 'dry_asphalt']
    assert back_start == 395.0 + bench.LOW_PLATEAU_M
    assert [s.transition_m for s in trip.surfaces[3:]] == [15.0, 15.0]
    last = trip.surfaces[-1]
    assert trip.route_length_m == last.start_m + bench.BACK_PLATEAU_M
    assert bench.rising_blend_middle(trip, back_start, 0.65) == last.start_m + 7.5


def test_wet_slush_drives_back_to_dry_asphalt() -> None:
    trip, back_start = bench.round_trip(bench.scenario('wet_to_slush'), 'dry_asphalt')
    assert [s.surface for s in trip.surfaces] == ['wet_asphalt', 'slush', 'dry_asphalt']
    assert trip.surfaces[-1].mu == 0.85 and trip.surfaces[-1].start_m == back_start
    with pytest.raises(ValueError, match='rises'):
        bench.rising_blend_middle(bench.round_trip(bench.scenario('wet_to_slush'))[0],
                                  back_start, 0.7)


def test_ice_change_is_placed_relative_to_the_curve() -> None:
    sc = bench.ice_at_curve(-80.0)
    assert [s.surface for s in sc.surfaces] == ['dry_asphalt', 'ice']
    assert sc.surfaces[1].start_m == bench.CHANGE_AT_M
    assert sc.curves[0].start_m == bench.CHANGE_AT_M - 80.0
    assert sc.route_length_m is not None and sc.duration_s is None

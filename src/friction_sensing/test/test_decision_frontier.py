"""The decision frontier's estimators and oracle (bench/decision_frontier.py)."""

from __future__ import annotations

from dataclasses import replace
import importlib.util
from pathlib import Path
import sys

import numpy as np
import pytest

pytest.importorskip('daq_driver.world_family')
_BENCH = Path(__file__).resolve().parents[1] / 'bench'
_saved_path = list(sys.path)
for _name in ('held_out_benchmark', 'decision_frontier'):
    _spec = importlib.util.spec_from_file_location(_name, _BENCH / f'{_name}.py')
    _module = importlib.util.module_from_spec(_spec)
    sys.modules.setdefault(_name, _module)  # dataclasses look it up
    _spec.loader.exec_module(sys.modules[_name])
sys.path[:] = _saved_path  # the bench scripts put the source tree first
frontier = sys.modules['decision_frontier']

FS = 400.0


def test_the_gain_from_statistics_is_the_slope_that_makes_the_output_flat() -> None:
    rng = np.random.default_rng(3)
    n = round(600 * FS)
    t = np.arange(n) / FS
    term = 80.0 * (1.0 + np.sin(2 * np.pi * t / 3.0)) + 20.0 * rng.standard_normal(n)
    mean = 1200.0 + 50.0 * np.sin(2 * np.pi * t / 300.0) - 1.7 * term
    valid = np.ones(n, dtype=bool)
    assert frontier.gain_from_statistics(mean, term, valid, FS) == pytest.approx(1.7, rel=0.02)
    # invalid blocks do not count, whatever they hold
    mean[: n // 2] = 0.0
    valid[: n // 2] = False
    assert frontier.gain_from_statistics(mean, term, valid, FS) == pytest.approx(1.7, rel=0.02)


def test_the_oracle_removes_the_airborne_samples_and_the_road_after_them() -> None:
    sim = frontier.simulate(frontier.scenario('long_dry_drive').with_duration(20.0), seed=4)
    normal = sim.normal_force_n.copy()
    normal[:] = 1500.0
    normal[4000:4010] = 0.0
    sim = replace(sim, normal_force_n=normal)
    cut, share = frontier.without_contact_loss(sim)
    gone = np.isnan(cut.lateral_force_n)
    after = sim.position_m - sim.position_m[4009]
    expected = np.zeros(len(sim), dtype=bool)
    expected[4000:] = (np.arange(len(sim)) < 4010)[4000:] | (after[4000:] < 0.75)
    assert np.array_equal(gone, expected)
    assert share == pytest.approx(expected.mean())
    assert np.array_equal(cut.lateral_force_n[~gone], sim.lateral_force_n[~gone])


def test_at_scale_multiplies_only_the_alarm_level() -> None:
    base = frontier.load_pipeline_config(frontier.DEFAULT_PARAMS)
    scaled = frontier.at_scale(base, 4.0)
    assert scaled.detector.weighted_threshold == 4.0 * base.detector.weighted_threshold
    assert replace(scaled.detector, weighted_threshold=base.detector.weighted_threshold) \
        == base.detector

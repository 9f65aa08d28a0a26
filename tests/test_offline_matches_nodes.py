"""The offline command and the three running friction nodes agree sample for sample.

One simulated dry -> ice -> dry run is written to CSV, then processed twice with the same
parameter file: by `ros2 run friction_sensing offline`, and by daq_node replaying the CSV
into steering_compensation_node -> filter_node -> change_detector_node over DDS.
"""

from __future__ import annotations

import csv
import subprocess

import numpy as np
import pytest

from friction_msgs.msg import FrictionEstimate, SurfaceChangeEvent
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.node_support import RELIABLE_ALL, default_parameters_file

from node_processes import executable, interrupt, start
from topic_probe import TopicProbe

EVENT_QOS_DEPTH = 10


@pytest.fixture(scope='module')
def run_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp('offline') / 'dry_ice_dry.csv'
    subprocess.run([str(executable('daq_driver', 'simulate')), '--scenario',
                    'dry_ice_dry_30mph', '--duration', '30', '--output-csv', str(path)],
                   check=True, timeout=120)
    return path


def csv_speed(run_csv) -> np.ndarray:
    with open(run_csv, newline='') as f:
        return np.array([float(r['speed_mps']) for r in csv.DictReader(f)])


def offline(run_csv, tmp_path) -> dict[str, np.ndarray]:
    out = tmp_path / 'out.csv'
    subprocess.run([str(executable('friction_sensing', 'offline')), '--params-file',
                    str(default_parameters_file()), '--input', str(run_csv), '--output',
                    str(out)], check=True, timeout=120)
    with open(out, newline='') as f:
        rows = list(csv.DictReader(f))
    return {'mu': np.array([float(r['mu']) for r in rows]),
            'low_friction': np.array([int(r['low_friction']) for r in rows])}


def decisions(events: list[SurfaceChangeEvent], n: int) -> np.ndarray:
    """Per-sample low_friction from the events: each holds from its sequence on."""
    low = np.zeros(n, np.uint8)
    for event in sorted(events, key=lambda e: e.sequence):
        low[event.sequence:] = 1 if event.low_friction else 0
    return low


def test_offline_and_nodes_give_the_same_mu_and_decisions(run_csv, tmp_path):
    expected = offline(run_csv, tmp_path)
    n = len(expected['mu'])
    params = ['--ros-args', '--params-file', str(default_parameters_file()),
              '-p', 'reliable:=true']
    with TopicProbe('offline_probe') as probe:
        probe.record('/friction/estimate', FrictionEstimate, RELIABLE_ALL)
        probe.record('/friction/surface_event', SurfaceChangeEvent, EVENT_QOS_DEPTH)
        nodes = [start('friction_sensing', name, *params) for name in
                 ('steering_compensation_node', 'filter_node', 'change_detector_node')]
        graph = probe.node
        assert probe.wait_for(lambda: graph.count_subscribers('/friction_wheel/samples') >= 1
                              and graph.count_subscribers('/friction_wheel/compensated') >= 1
                              and graph.count_subscribers('/friction/estimate') >= 2, 60)
        probe.wait_for(lambda: False, 1.0)  # let the nodes match each other too
        daq = start('daq_driver', 'daq_node', '--ros-args', '-p', 'source:=csv',
                    '-p', f'csv.path:={run_csv}', '-p', 'rate_factor:=0.0',
                    '-p', 'reliable:=true')

        def received() -> int:
            return sum(len(m.mu) for m in probe.messages('/friction/estimate'))
        try:
            assert probe.wait_for(lambda: received() >= n, 120), f'{received()} of {n}'
            probe.wait_for(lambda: False, 1.0)  # the last events follow the last estimate
        finally:
            results = [interrupt(p) for p in (daq, *nodes)]
        assert all(code == 0 for code, _ in results), results
        estimates = probe.messages('/friction/estimate')
        events = probe.messages('/friction/surface_event')

    sequence = np.concatenate([m.first_sequence + np.arange(len(m.mu)) for m in estimates])
    assert np.array_equal(sequence, np.arange(n)), 'estimates lost, duplicated or reordered'
    valid = np.concatenate([np.asarray(m.valid, bool) for m in estimates])
    mu = np.where(valid, np.concatenate([np.asarray(m.mu) for m in estimates]), np.nan)
    assert np.array_equal(np.isnan(mu), np.isnan(expected['mu']))
    both = ~np.isnan(mu)
    assert both.sum() > 0.9 * n
    np.testing.assert_allclose(mu[both], expected['mu'][both], rtol=0, atol=1e-6)
    assert expected['low_friction'].any(), 'the run should contain a low-friction stretch'
    assert np.array_equal(decisions(events, n), expected['low_friction'])
    # the estimate carries the speed, and the detector schedules its entering threshold on it
    speed = np.concatenate([np.asarray(m.speed) for m in estimates])
    np.testing.assert_array_equal(speed, csv_speed(run_csv))
    detector = load_pipeline_config(default_parameters_file()).detector
    entered = [e for e in events if e.low_friction and e.test_statistic > 0.0]
    assert entered
    for event in entered:
        scheduled = detector.weighted_enter_threshold(speed[event.sequence:event.sequence + 1])
        assert event.threshold == pytest.approx(float(scheduled[0]), rel=1e-12)

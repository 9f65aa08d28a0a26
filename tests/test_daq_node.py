"""daq_node over DDS: sim stream integrity, bag and CSV replay, flags, zero offset."""

from __future__ import annotations

import math
import subprocess

from diagnostic_msgs.msg import DiagnosticArray
from graph_runner import latest_values
import numpy as np
import pytest
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from std_srvs.srv import Trigger

from daq_driver.bag_io import read_wheel_samples
from friction_msgs.msg import WheelSamples

from node_processes import executable, finish, interrupt, start
from topic_probe import TopicProbe

RELIABLE_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT_DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
"""The node's best-effort stream, with a history deep enough that a busy test process takes
every batch (the sensor-data profile keeps 5, 125 ms of batches)."""
TOPIC = '/friction_wheel/samples'


def daq(*params: str):
    args = ['--ros-args']
    for param in params:
        args += ['-p', param]
    return start('daq_driver', 'daq_node', *args)


def samples(batches: list[WheelSamples]) -> dict[str, np.ndarray]:
    """The batches joined per field, with the sequence number of every sample."""
    return {
        'sequence': np.concatenate([b.first_sequence + np.arange(len(b.lateral_force))
                                    for b in batches]),
        'force': np.concatenate([np.asarray(b.lateral_force) for b in batches]),
        'flags': np.concatenate([np.asarray(b.flags, np.uint8) for b in batches]),
    }


def diagnostics_values(probe: TopicProbe) -> dict[str, str]:
    return latest_values(probe.messages('/diagnostics'), 'daq_node')


def test_sim_stream_is_contiguous_and_flag_free():
    with TopicProbe('daq_probe') as probe:
        probe.record(TOPIC, WheelSamples, BEST_EFFORT_DEEP)
        proc = daq('sim.scenario:=long_dry_drive')
        try:
            assert probe.wait_for(lambda: len(probe.messages(TOPIC)) >= 120, 30)
        finally:
            code, out = interrupt(proc)
        assert code == 0, out
        batches = probe.messages(TOPIC)
    joined = samples(batches)
    assert all(len(b.lateral_force) == 10 and b.sample_rate == 400.0 for b in batches)
    assert np.all(np.diff(joined['sequence']) == 1), 'sequence gap or duplicate'
    assert not joined['flags'].any()
    assert np.all(np.isfinite(joined['force'])) and 200.0 < joined['force'].mean() < 2000.0


@pytest.fixture(scope='module')
def recorded_bag(tmp_path_factory):
    """A 20 s simulated skid-pad run written to MCAP by the `simulate` tool."""
    path = tmp_path_factory.mktemp('bags') / 'skid_pad_20mph'
    subprocess.run([str(executable('daq_driver', 'simulate')), '--scenario', 'skid_pad_20mph',
                    '--duration', '20', '--output-bag', str(path)], check=True, timeout=120)
    return path


@pytest.mark.parametrize('rate_factor', ['10.0', '0.0'])
def test_bag_replay_delivers_every_sample_once_in_order(recorded_bag, rate_factor):
    recorded = list(read_wheel_samples(recorded_bag, '/friction_wheel/samples'))
    expected = np.concatenate([np.asarray(b.lateral_force_n) for b in recorded])
    with TopicProbe('bag_probe') as probe:
        probe.record(TOPIC, WheelSamples, RELIABLE_ALL)
        proc = daq('source:=bag', f'bag.path:={recorded_bag}', f'rate_factor:={rate_factor}',
                   'reliable:=true')
        try:
            assert probe.wait_for(lambda: len(probe.messages(TOPIC)) >= len(recorded), 60), \
                f'{len(probe.messages(TOPIC))} of {len(recorded)} messages'
        finally:
            code, out = interrupt(proc)
        assert code == 0, out
        joined = samples(probe.messages(TOPIC))
    assert len(joined['force']) == len(expected)
    assert np.array_equal(joined['sequence'], np.arange(len(expected)))
    assert np.array_equal(joined['force'], expected)


def write_csv(path, rows):
    lines = ['time_s,lateral_force_n,lateral_accel_mps2,vertical_accel_mps2,speed_mps,extra']
    lines += [','.join(str(v) for v in row) for row in rows]
    path.write_text('\n'.join(lines) + '\n')


def test_csv_with_nan_saturation_and_a_gap_is_flagged_not_lost(tmp_path):
    rows = [[i / 400.0, 1000.0 + i, 0.1, -0.2, 13.4, 7] for i in range(60)]
    rows[10][1] = 'nan'           # a NaN force
    rows[20][1] = 9000.0          # beyond the 1000 lbf load cell: saturated
    del rows[30:33]               # three samples missing
    csv = tmp_path / 'run.csv'
    write_csv(csv, rows)
    with TopicProbe('csv_probe') as probe:
        probe.record(TOPIC, WheelSamples, RELIABLE_ALL)
        probe.record('/diagnostics', DiagnosticArray, 10)
        proc = daq('source:=csv', f'csv.path:={csv}', 'reliable:=true',
                   'diagnostics_period_s:=0.2')
        try:
            assert probe.wait_for(
                lambda: sum(len(b.lateral_force) for b in probe.messages(TOPIC)) >= 57, 30)
            assert probe.wait_for(lambda: diagnostics_values(probe).get('samples') == '57', 10)
        finally:
            code, out = interrupt(proc)
        assert code == 0, out
        joined = samples(probe.messages(TOPIC))
        diag = diagnostics_values(probe)
    assert len(joined['force']) == 57                    # every recorded row arrives
    assert math.isnan(joined['force'][10])               # NaN passed on, flagged
    assert joined['flags'][10] & WheelSamples.FLAG_NON_FINITE
    assert joined['flags'][20] & WheelSamples.FLAG_SATURATED
    gap = np.flatnonzero(np.diff(joined['sequence']) != 1)
    assert gap.tolist() == [29] and joined['sequence'][30] - joined['sequence'][29] == 4
    assert joined['flags'][30] & WheelSamples.FLAG_DROPOUT_BEFORE
    good = (joined['flags'] & (WheelSamples.FLAG_NON_FINITE | WheelSamples.FLAG_SATURATED)) == 0
    assert good.sum() == 55 and np.all(np.isfinite(joined['force'][good]))
    assert diag['dropped_samples'] == '3' and diag['non_finite_samples'] == '1'
    assert diag['saturated_samples'] == '1'


def test_zero_offset_service_removes_the_sensor_offsets(tmp_path):
    standstill = tmp_path / 'standstill.yaml'
    standstill.write_text('name: standstill\nduration_s: 600\nspeed: {constant: 0}\n'
                          'surfaces:\n  - {surface: dry_asphalt}\n')
    with TopicProbe('zero_probe') as probe:
        probe.record(TOPIC, WheelSamples, qos_profile_sensor_data)
        proc = daq(f'sim.scenario:={standstill}', 'sim.sensor_offsets_v:=[0.2, 0.1, -0.1, 0.0]',
                   'zero_offset_window_s:=1.0')
        try:
            assert probe.wait_for(lambda: len(probe.messages(TOPIC)) >= 60, 30)
            before = samples(probe.messages(TOPIC)[-40:])['force'].mean()
            # zeroing twice at standstill gives the same offsets, so a resend is harmless
            response = probe.call(Trigger, '/daq_node/zero_offset', Trigger.Request())
            assert response.success, response.message
            count = len(probe.messages(TOPIC))  # skip what was in flight at the response
            assert probe.wait_for(lambda: len(probe.messages(TOPIC)) >= count + 80, 15)
            after = probe.messages(TOPIC)[-40:]
        finally:
            code, out = interrupt(proc)
        assert code == 0, out
    assert before > 0.85 * 1500 + 0.2 * 500 - 30     # static load + 0.2 V * 500 N/V
    assert abs(samples(after)['force'].mean()) < 10.0
    assert abs(np.concatenate([b.vertical_acceleration for b in after]).mean()) < 0.05


@pytest.mark.parametrize(('params', 'message'), [
    (('source:=floppy',), "unknown source 'floppy'"),
    (('source:=comedi',), 'comedi'),
    (('source:=csv', 'csv.path:=/nonexistent.csv'), '/nonexistent.csv'),
    (('source:=bag', 'bag.path:=/nonexistent_bag'), '/nonexistent_bag'),
])
def test_bad_source_settings_fail_clearly(params, message):
    proc = daq(*params)
    code, out = finish(proc, timeout=30)
    assert code == 1, out
    assert message in out and 'Traceback' not in out, out

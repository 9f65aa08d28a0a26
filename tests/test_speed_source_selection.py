"""daq_node's speed from the vehicle bus over DDS: stamped while fresh, NaN and
FLAG_SPEED_STALE once stale, and an estimate on such samples is invalid; from the
simulated speed-sensor pulses."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped
from graph_runner import latest_values
import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from daq_driver.sample_flags import SampleFlag
from friction_msgs.msg import WheelSamples
from friction_sensing.pipeline import EstimationStage
from friction_sensing.pipeline_config import PipelineConfig

from node_processes import WORKSPACE, finish, interrupt, start
from topic_probe import TopicProbe

DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
SAMPLES = '/friction_wheel/samples'


def test_flag_matches_the_message_constant() -> None:
    assert WheelSamples.FLAG_SPEED_STALE == SampleFlag.SPEED_STALE


def test_bus_speed_is_used_while_fresh_and_flagged_once_stale():
    with TopicProbe('speed_probe') as probe:
        probe.record(SAMPLES, WheelSamples, DEEP)
        probe.record('/diagnostics', DiagnosticArray, 10)
        twist = probe.publisher('/vehicle/twist', TwistStamped, qos_profile_sensor_data)
        proc = start('daq_driver', 'daq_node', '--ros-args', '-p', 'speed.source:=bus',
                     '-p', 'speed.bus_max_age_s:=0.3', '-p', 'diagnostics_period_s:=0.2')
        try:
            assert probe.wait_for(lambda: twist.get_subscription_count() >= 1, 30)
            msg = TwistStamped()
            msg.twist.linear.x = 7.25

            def fresh() -> bool:
                twist.publish(msg)
                batches = probe.messages(SAMPLES)
                return bool(batches) and list(batches[-1].speed) == [7.25] * 10
            assert probe.wait_for(fresh, 20)
            stop = len(probe.messages(SAMPLES))
            stopped_at = time.monotonic()
            assert probe.wait_for(lambda: any(
                b.flags[0] & WheelSamples.FLAG_SPEED_STALE
                for b in probe.messages(SAMPLES)[stop:]), 10)
            assert time.monotonic() - stopped_at >= 0.3
            assert probe.wait_for(lambda: latest_values(
                probe.messages('/diagnostics'), 'daq_node').get('speed_stale') == 'True', 5)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    values = latest_values(probe.messages('/diagnostics'), 'daq_node')
    assert values['speed_source'] == 'bus' and float(values['speed_age_s']) > 0.3
    for batch in probe.messages(SAMPLES):
        speed = np.asarray(batch.speed)
        stale = (np.asarray(batch.flags) & WheelSamples.FLAG_SPEED_STALE) != 0
        assert np.isnan(speed[stale]).all()             # stale: never a number
        assert (speed[~stale] == 7.25).all()            # fresh: the bus speed, not analog
        assert not (np.asarray(batch.flags) & WheelSamples.FLAG_NON_FINITE).any()


def test_stale_speed_makes_the_estimate_invalid():
    config = PipelineConfig()
    n = 4 * int(config.sample_rate_hz)
    force = np.full(n, 0.8 * config.friction.normal_force_n)
    speed = np.full(n, 13.4)
    flags = np.zeros(n, np.uint8)
    speed[n // 2:] = np.nan
    flags[n // 2:] |= np.uint8(SampleFlag.SPEED_STALE)
    estimate = EstimationStage(config).process(force, np.zeros(n), speed, flags)
    assert estimate.valid[n // 2 - 1]
    assert not estimate.valid[n // 2:].any()


def test_pulse_speed_of_the_simulated_truck_follows_its_analog_speed():
    """speed.source pulse on the simulator: the speed counted from the simulated VSS pulses
    (5 a metre over 0.25 s) is the drive's own speed within a pulse a window; only the
    first batch, before two counter readings, is stale. A recording has no counter."""
    with TopicProbe('pulse_probe') as probe:
        probe.record(SAMPLES, WheelSamples, DEEP)
        probe.record('/diagnostics', DiagnosticArray, 10)
        proc = start('daq_driver', 'daq_node', '--ros-args', '-p', 'speed.source:=pulse',
                     '-p', 'sim.scenario:=skid_pad_30mph', '-p', 'diagnostics_period_s:=0.2')
        try:
            assert probe.wait_for(lambda: len(probe.messages(SAMPLES)) >= 200, 30)
            assert probe.wait_for(lambda: latest_values(
                probe.messages('/diagnostics'), 'daq_node').get('speed_source') == 'pulse', 5)
        finally:
            code, out = interrupt(proc)
    assert code == 0, out
    values = latest_values(probe.messages('/diagnostics'), 'daq_node')
    assert values['speed_stale'] == 'False' and values['pulse_counter_error'] == ''
    batches = probe.messages(SAMPLES)
    speeds = np.array([b.speed[0] for b in batches if b.first_sequence >= 400])
    assert np.all(np.abs(speeds - 13.41) <= 1.0 / (5.0 * 0.25) + 0.05), speeds
    stale = [b.first_sequence for b in batches
             if np.asarray(b.flags)[0] & WheelSamples.FLAG_SPEED_STALE]
    assert stale == [0] if batches[0].first_sequence == 0 else not stale

    bag = WORKSPACE / 'tests' / 'regression' / 'bags' / 'skid_pad_50mph'
    code, out = finish(start('daq_driver', 'daq_node', '--ros-args', '-p', 'source:=bag',
                             '-p', f'bag.path:={bag}', '-p', 'speed.source:=pulse'), 30)
    assert code == 1 and 'speed.source pulse needs the sim or comedi source' in out, out

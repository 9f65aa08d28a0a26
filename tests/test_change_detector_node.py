"""change_detector_node: its threshold follows the speed; its decision is live state.

Estimates of a dry -> ice step are published to a running change_detector_node, once
with the speed of every sample and once without it (an estimate from before the speed
field): the low-friction event carries the scheduled threshold, or the constant one with a
warning, and the node keeps running. Event stamps never go below the clock's zero.
"""

from __future__ import annotations

import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.time import Time

from applicator_control.qos import DECISION_QOS
from friction_msgs.msg import FrictionDecision, FrictionEstimate, SurfaceChangeEvent
from friction_sensing.change_detector_node import ChangeDetectorNode
from friction_sensing.config_loader import load_pipeline_config
from friction_sensing.node_support import default_parameters_file

from node_processes import interrupt, start
from topic_probe import TopicProbe

BATCH = 10
RATE_HZ = 400.0
NORMAL_FORCE_N = 1500.0
SPEED_MPS = 8.94  # 20 mph


def estimates(with_speed: bool) -> list[FrictionEstimate]:
    """2 s of dry (mu 0.85) then 1 s of ice (0.15), with a little noise."""
    rng = np.random.default_rng(4)
    mu = np.r_[np.full(800, 0.85), np.full(400, 0.15)] + 0.01 * rng.standard_normal(1200)
    out = []
    for start_index in range(0, mu.size, BATCH):
        part = mu[start_index:start_index + BATCH]
        msg = FrictionEstimate(
            first_sequence=start_index, sample_rate=RATE_HZ, mu=part.tolist(),
            mu_stddev=[0.01] * BATCH, filtered_force=(part * NORMAL_FORCE_N).tolist(),
            valid=[True] * BATCH, normal_force=NORMAL_FORCE_N,
            filter_type=FrictionEstimate.FILTER_FUSED)
        msg.header.stamp = Time(nanoseconds=round(start_index / RATE_HZ * 1e9)).to_msg()
        if with_speed:
            msg.speed = [SPEED_MPS] * BATCH
        out.append(msg)
    return out


@pytest.mark.parametrize('with_speed', [True, False], ids=['speed', 'no-speed'])
def test_the_event_threshold_follows_the_speed(with_speed):
    detector = load_pipeline_config(default_parameters_file()).detector
    scheduled = float(detector.weighted_enter_threshold(np.array([SPEED_MPS]))[0])
    assert scheduled > 2.0 * detector.weighted_threshold  # the two cases differ
    expected = scheduled if with_speed else detector.weighted_threshold
    proc = start('friction_sensing', 'change_detector_node')
    try:
        with TopicProbe('change_detector_probe') as probe:
            probe.record('/friction/surface_event', SurfaceChangeEvent, 10)
            pub = probe.publisher('/friction/estimate', FrictionEstimate,
                                  QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
            assert probe.wait_for(lambda: pub.get_subscription_count() >= 1, 30)
            for msg in estimates(with_speed):
                pub.publish(msg)
                probe.wait_for(lambda: False, 0.002)
            assert probe.wait_for(
                lambda: any(e.low_friction for e in probe.messages('/friction/surface_event')),
                20)
            [event] = [e for e in probe.messages('/friction/surface_event') if e.low_friction]
            assert proc.poll() is None, 'the node must keep running'
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    assert 'Traceback' not in out
    assert 800 <= event.sequence <= 800 + 40
    assert event.threshold == pytest.approx(expected, rel=1e-12)
    assert event.test_statistic > event.threshold
    assert ('not speed-scheduled' in out) is not with_speed, out


def test_a_change_before_the_clock_zero_is_stamped_zero():
    # sim time starts at 0: a change found in the first batch, moved back by the filter
    # delay, would lie before it (a negative time, which rclpy refuses)
    assert Time.from_msg(ChangeDetectorNode.stamp(0, 10, RATE_HZ, 0)).nanoseconds == 0
    assert Time.from_msg(ChangeDetectorNode.stamp(0, 10, RATE_HZ, 30)).nanoseconds \
        == 50_000_000


def test_the_decision_is_live_state_that_a_restart_or_a_parameter_change_resets():
    """friction/decision: unknown at start-up, low once the ice has settled, published at
    a fixed rate; a restarted input stream (its sequence going back, as from a restarted
    daq_node) and a parameter change make it unknown at once."""
    proc = start('friction_sensing', 'change_detector_node')
    topic = '/friction/decision'
    try:
        with TopicProbe('decision_probe') as probe:
            probe.record(topic, FrictionDecision, DECISION_QOS)
            pub = probe.publisher('/friction/estimate', FrictionEstimate,
                                  QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
            assert probe.wait_for(lambda: pub.get_subscription_count() >= 1, 30)
            assert probe.wait_for(lambda: probe.messages(topic), 10)
            first = probe.messages(topic)[0]
            assert first.decision == FrictionDecision.DECISION_UNKNOWN
            assert first.reason == 'no estimate yet'
            stream = estimates(with_speed=True)
            for msg in stream:
                pub.publish(msg)
                probe.wait_for(lambda: False, 0.002)
            assert probe.wait_for(lambda: probe.messages(topic)[-1].decision
                                  == FrictionDecision.DECISION_LOW, 10)
            low = [t for t, m in probe.timed_messages(topic)
                   if m.decision == FrictionDecision.DECISION_LOW]
            probe.wait_for(lambda: False, 1.0)
            repeats = [t for t, m in probe.timed_messages(topic) if t > low[0]]
            assert 5 <= len(repeats) <= 20, 'the decision must repeat at about 10 Hz'
            pub.publish(stream[0])  # the stream starts again: sequence 0
            assert probe.wait_for(lambda: probe.messages(topic)[-1].decision
                                  == FrictionDecision.DECISION_UNKNOWN, 5)
            assert 'input stream restarted' in probe.messages(topic)[-1].reason
            for msg in stream[1:]:
                pub.publish(msg)
                probe.wait_for(lambda: False, 0.002)
            assert probe.wait_for(lambda: probe.messages(topic)[-1].decision
                                  == FrictionDecision.DECISION_LOW, 10)
            value = Parameter('x', value=0.55).to_parameter_msg().value
            result = probe.call(SetParameters, '/change_detector_node/set_parameters',
                                SetParameters.Request(parameters=[
                                    ParameterMsg(name='mu_on_below', value=value)])).results[0]
            assert result.successful, result.reason
            assert probe.wait_for(lambda: probe.messages(topic)[-1].decision
                                  == FrictionDecision.DECISION_UNKNOWN, 5)
            assert probe.messages(topic)[-1].reason == 'parameters changed'
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    assert 'Traceback' not in out

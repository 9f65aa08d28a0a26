"""Bad parameters give one clear message at start-up, or a rejected set at runtime.

Never a traceback: a user on the truck must see what to fix.
"""

from __future__ import annotations

import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter

from node_processes import finish, interrupt, start
from topic_probe import TopicProbe

START_UP_CASES = [
    ('friction_sensing', 'filter_node', 'biased_qmf.window_s:=-0.25', 'window_s'),
    ('friction_sensing', 'filter_node', 'filter_type:=kalman', 'filter_type'),
    ('friction_sensing', 'change_detector_node', 'mu_on_below:=1.5', 'mu_on_below'),
    ('friction_sensing', 'steering_compensation_node', 'lag_max_s:=-1.0', 'lag'),
    ('friction_sensing', 'steering_compensation_node', 'curvature_source:=gyro',
     'curvature_source'),
    ('friction_sensing', 'steering_compensation_node', 'yaw_rate_max_age_s:=5.0',
     'yaw_rate_max_age_s'),
    ('friction_sensing', 'steering_compensation_node', 'steering_ratio:=50.0',
     'steering_ratio'),
    ('daq_driver', 'daq_node', 'source:=floppy', "unknown source 'floppy'"),
    ('applicator_control', 'relay_node', 'backend:=solenoid', "unknown relay backend"),
    ('applicator_control', 'relay_node', 'watchdog_s:=10.0', 'watchdog_s'),
    ('applicator_control', 'controller_node', 'material:=gravel', 'gravel'),
    ('applicator_control', 'controller_node', 'heartbeat_period_s:=1.0', 'heartbeat_period_s'),
    ('applicator_control', 'controller_node', 'estimate_timeout_s:=5.0', 'estimate_timeout_s'),
    ('applicator_control', 'controller_node', 'max_temperature_age_s:=600.0',
     'max_temperature_age_s'),
    ('applicator_control', 'controller_node', 'fleet_hint_fix_timeout_s:=60.0',
     'fleet_hint_fix_timeout_s'),
    ('friction_sensing', 'change_detector_node', 'decision_period_s:=2.0', 'decision_period_s'),
    ('roadwatch_driver', 'roadwatch_node', 'stale_timeout_s:=-1.0', 'timeout_s'),
    ('applicator_control', 'treatment_logger_node', 'segment_length_m:=-1.0',
     'segment_length_m'),
]


@pytest.mark.parametrize(('package', 'node', 'param', 'expected'), START_UP_CASES,
                         ids=[f'{c[1]}-{c[2].split(":=")[0]}' for c in START_UP_CASES])
def test_a_bad_parameter_stops_the_node_with_a_clear_message(package, node, param, expected):
    proc = start(package, node, '--ros-args', '-p', param)
    code, out = finish(proc, timeout=60)
    assert code != 0, out
    assert expected in out, out
    assert 'Traceback' not in out, out


RUNTIME_CASES = [
    ('friction_sensing', 'filter_node', Parameter('biased_qmf.window_s', value=-1.0)),
    ('friction_sensing', 'change_detector_node', Parameter('mu_on_below', value=1.2)),
    ('friction_sensing', 'steering_compensation_node',
     Parameter('curvature_source', value='gyro')),
    ('friction_sensing', 'steering_compensation_node', Parameter('wheelbase_m', value=1.0)),
    ('applicator_control', 'controller_node', Parameter('mu_on_below', value=0.9)),
    ('applicator_control', 'controller_node', Parameter('max_temperature_age_s', value=600.0)),
    ('applicator_control', 'controller_node', Parameter('stall_s', value=1.0)),
    ('applicator_control', 'controller_node', Parameter('fleet_hint_max_age_s', value=60.0)),
    ('applicator_control', 'treatment_logger_node', Parameter('max_segment_s', value=0.0)),
    ('daq_driver', 'daq_node', Parameter('calibration.lateral_force.gain', value=0.0)),
    ('applicator_control', 'relay_node', Parameter('watchdog_s', value=0.2)),
    ('applicator_control', 'relay_node', Parameter('watchdog_s', value=3.0)),
]


@pytest.mark.parametrize(('package', 'node', 'parameter'), RUNTIME_CASES,
                         ids=[f'{c[1]}-{c[2].name}' for c in RUNTIME_CASES])
def test_a_bad_runtime_change_is_rejected_and_the_node_keeps_running(package, node, parameter):
    proc = start(package, node)
    try:
        with TopicProbe('parameter_probe') as probe:
            request = SetParameters.Request(parameters=[parameter.to_parameter_msg()])
            result = probe.call(SetParameters, f'/{node}/set_parameters', request).results[0]
            assert not result.successful
            assert result.reason, 'a rejected change must say why'
            assert proc.poll() is None, 'the node must survive a rejected change'
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    assert 'Traceback' not in out


def test_a_good_runtime_change_is_accepted():
    proc = start('friction_sensing', 'change_detector_node')
    try:
        with TopicProbe('parameter_probe') as probe:
            value = ParameterMsg(name='mu_on_below',
                                 value=Parameter('x', value=0.55).to_parameter_msg().value)
            result = probe.call(SetParameters, '/change_detector_node/set_parameters',
                                SetParameters.Request(parameters=[value])).results[0]
            assert result.successful, result.reason
    finally:
        code, out = interrupt(proc)
    assert code == 0, out

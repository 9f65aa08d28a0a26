"""The operator's controls over DDS: modes, the manual blast and a mode kept across restarts.

The installed controller and relay, fed a cold icy road from the test: a mode request
changes what the relay does, a repeated request id changes nothing, a blast ends by
itself, and the mode survives a restart of the controller through its state file.
"""

from __future__ import annotations

import json

from diagnostic_msgs.msg import DiagnosticArray
from graph_runner import latest_values
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from std_srvs.srv import Trigger

from applicator_control.qos import COMMAND_QOS, STATE_QOS
from friction_msgs.msg import ApplicationCommand, ApplicatorState, ControllerStatus
from friction_msgs.srv import SetMode

from node_processes import finish, interrupt, start
from road_feed import RoadFeed
from topic_probe import TopicProbe

BLAST_S = 2.0


@pytest.fixture
def probe():
    with TopicProbe('operator_probe') as p:
        p.record('/applicator/state', ApplicatorState, STATE_QOS)
        p.record('/applicator/controller_status', ControllerStatus, STATE_QOS)
        p.record('/diagnostics', DiagnosticArray, 50)
        p.record('/applicator/command', ApplicationCommand, COMMAND_QOS)
        yield p


def relay_on(probe: TopicProbe) -> bool:
    states = probe.messages('/applicator/state')
    return bool(states) and states[-1].applicator_on


def status(probe: TopicProbe) -> ControllerStatus | None:
    statuses = probe.messages('/applicator/controller_status')
    return statuses[-1] if statuses else None


def controller(state_file, *args: str):
    return start('applicator_control', 'controller_node', '--ros-args',
                 '-p', f'mode_state_file:={state_file}', '-p', f'manual_blast_s:={BLAST_S}',
                 *args)


def seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def set_mode_parameter(probe: TopicProbe, mode: str):
    value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=mode)
    response = probe.call(SetParameters, '/controller_node/set_parameters',
                          SetParameters.Request(parameters=[Parameter(name='mode',
                                                                      value=value)]))
    return response.results[0]


def test_modes_blast_and_restart_over_dds(probe, tmp_path):
    state_file = tmp_path / 'controller_mode.json'
    relay = start('applicator_control', 'relay_node', '--ros-args', '-p', 'watchdog_s:=1.0',
                  '-p', 'state_period_s:=0.05')
    control = controller(state_file, '-p', 'mode:=automatic')
    blast = probe.node.create_client(Trigger, '/controller_node/manual_blast')
    try:
        with RoadFeed(probe) as road:
            assert road.wait_for_subscribers(('estimate', 'decision', 'pavement'))
            assert probe.wait_for(lambda: relay_on(probe), 15), 'automatic treats the ice'

            answer = probe.call(SetMode, '/controller_node/set_mode',
                                SetMode.Request(mode='advisory', request_id=101))
            assert answer.success and answer.mode == 'advisory', answer.message
            assert probe.wait_for(lambda: not relay_on(probe), 2)
            assert not probe.wait_for(lambda: relay_on(probe), 1.5), 'advisory stays OFF'
            assert probe.wait_for(lambda: 'would treat here' in status(probe).reason, 2)
            assert status(probe).would_apply and not status(probe).command_on
            repeat = probe.call(SetMode, '/controller_node/set_mode',
                                SetMode.Request(mode='automatic', request_id=101))
            assert repeat.mode == 'advisory', 'a repeated id is answered, not applied'
            assert json.loads(state_file.read_text())['mode'] == 'advisory'

            road.mu, road.low = 0.9, False
            assert probe.wait_for(lambda: not status(probe).would_apply, 3)
            assert blast.wait_for_service(timeout_sec=10)
            before = len(probe.messages('/applicator/command'))
            future = blast.call_async(Trigger.Request())
            assert probe.wait_for(future.done, 10) and future.result().success
            assert probe.wait_for(lambda: relay_on(probe), 2), 'the blast spreads on dry road'
            assert status(probe).blast_remaining_s > 0.0
            assert probe.wait_for(lambda: not relay_on(probe), BLAST_S + 1.0), \
                'the blast ends by itself'
            assert probe.wait_for(lambda: status(probe).blast_remaining_s == 0.0
                                  and not status(probe).command_on, 1)
            blast_ons = [c for c in probe.messages('/applicator/command')[before:] if c.apply]
            assert len(blast_ons) >= BLAST_S / 0.2 - 1, 'the heartbeat renews the blast'
            first_on = seconds(blast_ons[0].header.stamp)
            for command in blast_ons:  # each lease: to the blast's end, 0.5 s at most
                lease_end = seconds(command.valid_until)
                assert lease_end <= first_on + BLAST_S + 0.01
                assert 0.0 < lease_end - seconds(command.header.stamp) <= 0.5 + 0.01

        code, output = interrupt(control)
        assert code == 0, output
        assert 'mode request 101 via service' in output and 'manual blast press 1' in output
        count = len(probe.messages('/applicator/controller_status'))
        control = controller(state_file)  # the package default is automatic
        assert probe.wait_for(
            lambda: len(probe.messages('/applicator/controller_status')) > count, 15)
        assert status(probe).mode == 'advisory', 'the mode survives the restart'

        assert set_mode_parameter(probe, 'off').successful
        assert probe.wait_for(lambda: status(probe).mode == 'off', 2)
        refused = set_mode_parameter(probe, 'turbo')
        assert not refused.successful and 'unknown mode' in refused.reason
        # a report may come between the mode change and the refusal: wait for one after both
        assert probe.wait_for(lambda: latest_values(
            probe.messages('/diagnostics'), 'controller_node: operator').get('mode') == 'off'
            and latest_values(probe.messages('/diagnostics'), 'controller_node: operator')
            .get('rejected_requests') == '1', 5)
        values = latest_values(probe.messages('/diagnostics'), 'controller_node: operator')
        assert values['mode_changes'] == '1' and values['rejected_requests'] == '1'
    finally:
        control.kill()
        finish(control)
        code, output = interrupt(relay)
    assert code == 0, output

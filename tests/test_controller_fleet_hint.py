"""The installed controller with fleet hints on, over DDS: another truck's low-friction
report at the truck's fix spreads on a road the own wheel finds dry, the status names
the hint, and the spreading ends at once when the fix stops coming."""

from __future__ import annotations

import re
import time

from applicator_control.fleet_link_node import hint_message
from applicator_control.qos import COMMAND_QOS, HINT_QOS, STATE_QOS
from friction_msgs.msg import ApplicationCommand, ControllerStatus, TreatmentSegment

from fleet_helpers import fleet_segment
from node_processes import interrupt, start
from road_feed import RoadFeed
from topic_probe import TopicProbe

FIX_TIMEOUT_S = 1.0


def test_a_fleet_hint_spreads_at_the_reported_spot_and_ends_with_the_fix():
    report = fleet_segment('plow-9', 1, time.time() - 30.0, mu=0.2)
    with TopicProbe('hint_probe') as probe:
        probe.record('/applicator/command', ApplicationCommand, COMMAND_QOS)
        probe.record('/applicator/controller_status', ControllerStatus, STATE_QOS)
        hint_pub = probe.publisher('/fleet/low_friction_ahead', TreatmentSegment, HINT_QOS)
        control = start('applicator_control', 'controller_node', '--ros-args',
                        '-p', 'fleet_hint_max_age_s:=600.0',
                        '-p', f'fleet_hint_fix_timeout_s:={FIX_TIMEOUT_S}')
        try:
            with RoadFeed(probe) as road:
                road.mu, road.low = 0.9, False  # the own wheel: dry
                road.fix = report.latitude[2], report.longitude[2]  # on the reported spot
                assert road.wait_for_subscribers(('estimate', 'decision', 'pavement', 'fix'))
                assert probe.wait_for(lambda: hint_pub.get_subscription_count() > 0, 20)
                hint_pub.publish(hint_message(report))

                def hint_on() -> bool:
                    commands = probe.messages('/applicator/command')
                    return bool(commands) and commands[-1].apply
                assert probe.wait_for(hint_on, 15), 'the hinted spot is treated'
                on = probe.messages('/applicator/command')[-1]
                assert re.search(r'fleet hint from truck plow-9, age \d+ s, 0 m', on.reason), \
                    on.reason
                assert probe.wait_for(lambda: (
                    s := probe.messages('/applicator/controller_status')[-1]
                ).fleet_hint_active and s.fleet_hint_truck == 'plow-9', 5)
                status = probe.messages('/applicator/controller_status')[-1]
                assert 25.0 < status.fleet_hint_age_s < 60.0
                assert status.fleet_hint_distance_m < 1.0

                road.fix = None
                stopped = time.monotonic()
                assert probe.wait_for(lambda: not hint_on(), FIX_TIMEOUT_S + 3.0)
                assert time.monotonic() - stopped >= FIX_TIMEOUT_S - 0.3
                off = probe.messages('/applicator/command')[-1]
                assert 'fleet hint from truck plow-9 ended (fix stale)' in off.reason, \
                    off.reason
        finally:
            code, output = interrupt(control)
    assert code == 0, output
    assert 'fleet hints on' in output


def test_with_the_default_parameters_the_controller_does_not_listen_for_hints():
    with TopicProbe('no_hint_probe') as probe:
        probe.record('/applicator/controller_status', ControllerStatus, STATE_QOS)
        hint_pub = probe.publisher('/fleet/low_friction_ahead', TreatmentSegment, HINT_QOS)
        control = start('applicator_control', 'controller_node')
        try:
            assert probe.wait_for(
                lambda: probe.messages('/applicator/controller_status'), 20)
            # its readers, created with the one for the relay's state, are known by now
            assert probe.wait_for(
                lambda: probe.node.count_subscribers('/applicator/state') == 1, 5)
            assert hint_pub.get_subscription_count() == 0
            assert probe.node.count_subscribers('/gnss/fix') == 0
            status = probe.messages('/applicator/controller_status')[-1]
            assert status.fleet_hint_truck == '' and not status.fleet_hint_active
        finally:
            code, output = interrupt(control)
    assert code == 0, output
    assert 'fleet hints on' not in output

"""Report §3.2 once: controller_node warns when the change detector decides by another
mu_on_below / mu_off_at than its own (the decision states the rule it was taken by)."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from node_processes import interrupt, start
from road_feed import RoadFeed
from topic_probe import TopicProbe

LAW = 'controller_node: applicator control law'


def law_status(probe: TopicProbe) -> DiagnosticStatus | None:
    found = [s for array in probe.messages('/diagnostics') for s in array.status
             if s.name == LAW]
    return found[-1] if found else None


def test_the_controller_warns_of_a_detector_deciding_by_another_rule():
    with TopicProbe('rule_probe') as probe:
        probe.record('/diagnostics', DiagnosticArray, 50)
        control = start('applicator_control', 'controller_node', '--ros-args',
                        '-p', 'mode:=advisory')
        try:
            with RoadFeed(probe) as road:
                assert road.wait_for_subscribers(('estimate', 'decision', 'pavement'))
                road.mu, road.low = 0.9, False
                ok = lambda: (s := law_status(probe)) is not None and s.level == s.OK  # noqa: E731
                assert probe.wait_for(ok, 15), law_status(probe)
                road.rule = (0.55, 0.6)
                warned = lambda: (s := law_status(probe)) is not None \
                    and s.level == s.WARN and 'decides low below 0.55' in s.message  # noqa: E731
                assert probe.wait_for(warned, 5), law_status(probe)
                assert 'this controller is set to 0.6 and 0.65' in law_status(probe).message
                road.rule = (0.6, 0.65)
                assert probe.wait_for(ok, 5), law_status(probe)
        finally:
            code, output = interrupt(control)
        assert code == 0, output

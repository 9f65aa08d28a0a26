"""fleet_link_node against a district router started here: segments published while the
router is stopped wait in the truck's outbox and arrive after it is back, every one
exactly once and in order; a second run of the node resumes the sequence."""

from __future__ import annotations

import time

import pytest
from sensor_msgs.msg import NavSatFix, NavSatStatus

from applicator_control.fleet.district import District, free_tcp_endpoint
from applicator_control.fleet.segment_store import SqliteStore
from applicator_control.qos import HINT_QOS
from applicator_control.treatment_logger_node import SEGMENT_QOS
from friction_msgs.msg import TreatmentSegment

from fleet_helpers import fleet_segment, segment_message
from node_processes import WORKSPACE, finish, interrupt, start, wait_until
from topic_probe import TopicProbe


@pytest.fixture
def probe():
    with TopicProbe('fleet_probe') as p:
        yield p


CONFIG = WORKSPACE / 'src' / 'applicator_control' / 'config' / 'fleet_link.yaml'


def link(endpoint: str, outbox, truck: str = 'plow-7'):
    """fleet_link_node with the package's defaults file and this test's endpoints."""
    return start('applicator_control', 'fleet_link_node', '--ros-args',
                 '--params-file', str(CONFIG),
                 '-p', f'truck:={truck}', '-p', f'router:={endpoint}',
                 '-p', f'outbox_file:={outbox}', '-p', 'ack_timeout_s:=1.0')


def stored_seqs(store: SqliteStore) -> list[int]:
    return [s.seq for s in store.segments()]


def test_outage_backlog_arrives_once_in_order(tmp_path, probe):
    endpoint = free_tcp_endpoint()
    store = SqliteStore(tmp_path / 'district.sqlite')
    district = District(store, 'district', [endpoint]).start()
    proc = link(endpoint, tmp_path / 'outbox.sqlite')
    pub = probe.publisher('/treatment/segment', TreatmentSegment, SEGMENT_QOS)
    try:
        assert probe.wait_for(lambda: pub.get_subscription_count() > 0, 30), finish(proc, 1)[1]
        now = time.time()
        for seq in range(1, 11):
            pub.publish(segment_message(seq, now + seq))
        assert wait_until(lambda: len(store.segments()) == 10, 20), stored_seqs(store)

        district.stop()                       # the link is cut
        for seq in range(11, 31):
            pub.publish(segment_message(seq, now + seq))
        time.sleep(1.0)                       # let the truck try, and fail, to send
        assert len(store.segments()) == 10
        district.start()                      # and restored
        assert wait_until(lambda: len(store.segments()) == 30, 30), stored_seqs(store)
        assert stored_seqs(store) == list(range(1, 31))
        assert [s.segment_id for s in store.segments()] == list(range(1, 31))
        assert district.service.refused == 0
    finally:
        code, log = interrupt(proc)
        district.stop()
    assert code == 0, log

    # a restart of the node continues the sequence from its outbox
    district.start()
    proc = link(endpoint, tmp_path / 'outbox.sqlite')
    pub = probe.publisher('/treatment/segment', TreatmentSegment, SEGMENT_QOS)
    try:
        assert probe.wait_for(lambda: pub.get_subscription_count() > 0, 30), finish(proc, 1)[1]
        pub.publish(segment_message(31, time.time()))
        assert wait_until(lambda: len(store.segments()) == 31, 20)
        assert stored_seqs(store) == list(range(1, 32))
    finally:
        interrupt(proc)
        district.stop()
        store.close()


def test_bad_truck_name_is_one_clear_error(tmp_path):
    proc = start('applicator_control', 'fleet_link_node', '--ros-args',
                 '-p', 'truck:=plow/7', '-p', f'outbox_file:={tmp_path / "o.sqlite"}')
    code, log = finish(proc, 20)
    assert code == 1
    assert "truck 'plow/7' is not" in log


def test_hint_publishes_other_trucks_low_friction_near_the_fix(tmp_path, probe):
    endpoint = free_tcp_endpoint()
    store = SqliteStore(tmp_path / 'district.sqlite')
    now = time.time()
    for seq in range(1, 21):                  # plow-9 found ice on its first 100 m
        store.add(fleet_segment('plow-9', seq, now - 60 + seq, 0.2 if seq <= 10 else 0.8))
    store.add(fleet_segment('plow-9', 21, now - 7200, 0.1))           # too old
    store.add(fleet_segment('plow-7', 1, now - 10, 0.1))              # our own report
    probe.record('/fleet/low_friction_ahead', TreatmentSegment, HINT_QOS)
    fix_pub = probe.publisher('/gnss/fix', NavSatFix, 10)
    with District(store, 'district', [endpoint]):
        proc = start('applicator_control', 'fleet_link_node', '--ros-args',
                     '-p', 'truck:=plow-7', '-p', f'router:={endpoint}',
                     '-p', f'outbox_file:={tmp_path / "outbox.sqlite"}',
                     '-p', 'hint_enabled:=true', '-p', 'hint_period_s:=0.5',
                     '-p', 'hint_radius_m:=300.0', '-p', 'hint_max_age_s:=600.0')
        try:
            first = fleet_segment('plow-9', 1, 0.0)
            fix = NavSatFix(latitude=first.latitude[0], longitude=first.longitude[0])
            fix.status.status = NavSatStatus.STATUS_FIX

            def hinted() -> bool:
                assert proc.poll() is None, finish(proc)[1]
                fix_pub.publish(fix)
                return len(probe.messages('/fleet/low_friction_ahead')) >= 10
            assert probe.wait_for(hinted, 30)
            time.sleep(1.5)                   # three more queries: nothing hinted twice
        finally:
            code, log = interrupt(proc)
    assert code == 0, log
    hints = probe.messages('/fleet/low_friction_ahead')
    assert sorted(h.segment_id for h in hints) == list(range(1, 11)), log
    assert all(h.shift == 'plow-9/shift_2026-12-21' and h.mu_mean < 0.6 for h in hints)
    store.close()

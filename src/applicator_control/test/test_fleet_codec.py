"""The fleet record: round trip with NaN, keys, and clear errors on bad input; the truck's
outbox numbers segments and keeps them across a reopen; the merge into a current map."""

from __future__ import annotations

from dataclasses import replace
import json
import math

import pytest

from applicator_control.fleet.friction_map import current_map
from applicator_control.fleet.outbox import Outbox
from applicator_control.fleet.segment_codec import (
    FleetFormatError,
    FleetSegment,
    decode,
    encode,
    parse_key,
    segment_key,
)

SEGMENT = FleetSegment(
    agency='district', truck='plow-7', shift='shift_2026-12-21', seq=3, segment_id=41,
    start_time=1.7e9, end_time=1.7e9 + 1.0, start_distance=400.0, length=10.0, speed=10.0,
    latitude=(44.974, 44.97401), longitude=(-93.234, -93.23388), mu_mean=0.31,
    mu_min=0.28, mu_valid_share=1.0, decision=2, pavement_temperature=math.nan,
    air_temperature=-7.5, applicator_on=True, time_on=1.0, treated_length=10.0,
    material='salt_brine', rate_lb_per_lane_mile=50.0, material_placed=0.31, flags=4)


def test_round_trip_keeps_every_field_and_nan():
    back = decode(encode(SEGMENT))
    assert math.isnan(back.pavement_temperature)
    assert replace(back, pavement_temperature=0.0) == \
        replace(SEGMENT, pavement_temperature=0.0)
    record = json.loads(encode(SEGMENT))
    assert record['v'] == 1 and record['pavement_temperature'] is None


def test_key_round_trip():
    assert SEGMENT.key == 'fleet/district/plow-7/segments/shift_2026-12-21/3'
    assert parse_key(SEGMENT.key) == ('district', 'plow-7', 'shift_2026-12-21', 3)


@pytest.mark.parametrize('name', ['', 'a/b', 'x*', 'a$b', 'x' * 65])
def test_names_that_break_keys_are_refused(name):
    with pytest.raises(FleetFormatError):
        segment_key('district', name, 'shift', 1)


@pytest.mark.parametrize('payload, message', [
    (b'\xff', 'not a JSON record'),
    (b'[1]', 'not a JSON object'),
    (json.dumps({**json.loads(encode(SEGMENT)), 'v': 2}).encode(), 'schema version 2'),
    (json.dumps({k: v for k, v in json.loads(encode(SEGMENT)).items() if k != 'mu_mean'})
     .encode(), "'mu_mean' is missing"),
    (json.dumps({**json.loads(encode(SEGMENT)), 'seq': '3'}).encode(), "'seq' has a bad"),
    (json.dumps({**json.loads(encode(SEGMENT)), 'latitude': [1.0]}).encode(),
     'different lengths'),
    (json.dumps({**json.loads(encode(SEGMENT)), 'truck': 'a/b'}).encode(), 'truck'),
])
def test_bad_records_are_named(payload, message):
    with pytest.raises(FleetFormatError, match=message):
        decode(payload)


def test_outbox_numbers_in_order_and_survives_a_reopen(tmp_path):
    box = Outbox(tmp_path / 'o.sqlite')
    numbered = [box.put(SEGMENT) for _ in range(3)]
    assert [s.seq for s in numbered] == [1, 2, 3]
    box.sent(1)
    box.close()
    box = Outbox(tmp_path / 'o.sqlite')
    assert [s.seq for s in box.pending()] == [2, 3]
    box.sent(2)
    box.sent(3)
    assert len(box) == 0
    assert box.put(SEGMENT).seq == 4          # never reused, even once emptied
    box.close()


def test_current_map_merges_by_cell_and_time():
    now = SEGMENT.end_time + 100.0
    older = replace(SEGMENT, seq=1, end_time=SEGMENT.end_time - 3600.0, mu_mean=0.8)
    same_time = replace(SEGMENT, seq=2, truck='plow-9', mu_mean=0.41, mu_min=0.2)
    far = replace(SEGMENT, seq=4, latitude=(45.0, 45.0), longitude=(-93.0, -93.0))
    stale = replace(far, seq=5, latitude=(46.0, 46.0), end_time=now - 7 * 3600.0)
    no_fix = replace(SEGMENT, seq=6, latitude=(), longitude=())
    cells = current_map([older, SEGMENT, same_time, far, stale, no_fix], now)
    assert len(cells) == 2
    here = min(cells, key=lambda c: c.lat)
    assert here.reports == 2 and here.trucks == ('plow-7', 'plow-9')
    assert here.mu == pytest.approx((0.31 + 0.41) / 2)   # the hour-old 0.8 is superseded
    assert here.mu_min == pytest.approx(0.2)
    assert here.age_s == pytest.approx(100.0)

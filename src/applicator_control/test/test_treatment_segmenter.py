"""The segmenter and the accounting on simulated drives with known truth."""

from __future__ import annotations

from itertools import pairwise
import math

import numpy as np
import pytest

from applicator_control.errors import ConfigurationError
from applicator_control.treatment_record.accounting import MaterialAccount
from applicator_control.treatment_record.fix_track import FixTrack, path_length_m
from applicator_control.treatment_record.segmenter import (
    Decision,
    Flag,
    RelayReading,
    Segmenter,
    SegmenterConfig,
    SegmentRecord,
)
from applicator_control.treatment_record.simulated_drive import TreatmentDrive, record_drive
from applicator_control.treatment_record.step_history import StepHistory
from snowplow_runtime.units import METRES_PER_MILE

T0 = 1_766_300_000.0
SAMPLE_DISTANCE_M = 18.0 / 400.0
"""Road between two samples at the drive's top speed: the resolution of an edge."""


@pytest.fixture(scope='module')
def drive() -> TreatmentDrive:
    return TreatmentDrive(T0, laps=2)


@pytest.fixture(scope='module')
def records(drive: TreatmentDrive) -> list[SegmentRecord]:
    return record_drive(drive)


def test_the_totals_equal_the_truth_of_the_drive(drive, records):
    account = MaterialAccount().add_all(records)
    truth = drive.true_pounds()
    edges = 2 * len(drive.spreading)
    # distance: 400 Hz rectangle rule on a piecewise-linear profile, within 0.05 %
    assert account.distance_m == pytest.approx(drive.distance(drive.duration_s), rel=5e-4)
    # treated road: each relay edge is placed to within one sample
    assert abs(account.treated_m - drive.true_treated_m()) <= edges * SAMPLE_DISTANCE_M
    assert set(account.pounds) == set(truth)
    for material, pounds in truth.items():
        rate = next(s.rate_lb_per_lane_mile for s in drive.spreading if s.material == material)
        tolerance = edges * SAMPLE_DISTANCE_M * rate / METRES_PER_MILE
        assert abs(account.pounds[material] - pounds) <= tolerance, material
    assert account.lane_miles_treated == pytest.approx(account.treated_m / METRES_PER_MILE)
    on_time = sum(min(s.end_s, drive.duration_s) - s.start_s for s in drive.spreading)
    assert account.time_on_s == pytest.approx(on_time, abs=edges / 400.0)


def test_segments_are_contiguous_and_at_most_one_length_long(records):
    for before, after in pairwise(records):
        assert after.start_time == before.end_time
        assert after.start_distance_m == pytest.approx(before.start_distance_m
                                                       + before.length_m)
    assert all(r.length_m < 10.0 + SAMPLE_DISTANCE_M for r in records)
    assert all(r.duration_s <= 30.0 + 1e-9 for r in records)  # the stop: by time


def test_a_segment_ends_at_each_change_of_the_relay(drive, records):
    for spreading in drive.spreading:
        for edge in (spreading.start_s, spreading.end_s):
            if edge < drive.duration_s:
                nearest = min(abs(r.start_time - (T0 + edge)) for r in records)
                assert nearest <= 1.0 / 400.0 + 1e-6
    for r in records:
        assert (r.time_on_s > 0.0) == r.applicator_on
        assert r.treated_m == pytest.approx(r.length_m if r.applicator_on else 0.0)
        expected_lb = r.rate_lb_per_lane_mile * r.treated_m / METRES_PER_MILE
        assert r.material_lb == pytest.approx(expected_lb)
        assert bool(r.material) == r.applicator_on


def test_stopped_and_spreading_places_nothing(drive, records):
    # 0 m/s from 80 to 85 s with the relay ON: the segment over it is long in time only
    stopped = next(r for r in records if r.start_time <= T0 + 82.5 < r.end_time)
    assert stopped.applicator_on and stopped.time_on_s > 5.0 + stopped.length_m / 6.0
    assert stopped.length_m < 10.0 + SAMPLE_DISTANCE_M
    assert stopped.material_lb == pytest.approx(250.0 * stopped.length_m / METRES_PER_MILE)


def test_friction_temperatures_and_decisions_are_carried(drive, records):
    low = [r for r in records if r.decision == Decision.LOW and r.mu_valid_share == 1.0]
    high = [r for r in records if r.decision == Decision.HIGH and r.mu_valid_share == 1.0]
    assert low and high
    # the decision follows the friction with a delay: compare the typical segment
    assert np.median([r.mu_mean for r in low]) < 0.3 < 0.7 < np.median([r.mu_mean for r in high])
    assert all(r.mu_min <= r.mu_mean for r in low + high)
    assert all(-17.0 < r.pavement_temp_c < -7.0 for r in records)
    assert all(r.air_temp_c == pytest.approx(r.pavement_temp_c - 3.0, abs=0.2)
               for r in records)
    assert records[0].decision == Decision.UNKNOWN
    slow = [r for r in records if r.speed_mps < 2.0]
    assert slow and all(r.flags & Flag.ESTIMATE_INVALID for r in slow)
    assert not any(r.flags & (Flag.TEMPERATURE_STALE | Flag.RELAY_UNKNOWN | Flag.RATE_UNKNOWN)
                   for r in records[1:])


def test_the_track_follows_the_route(drive, records):
    assert not any(r.flags & Flag.NO_FIX for r in records)
    driven = [r for r in records if r.length_m > 1.0]
    tracked = sum(path_length_m(r.path) for r in records)
    assert tracked == pytest.approx(sum(r.length_m for r in records), rel=5e-3)
    for r in driven:  # an end extrapolated past a corner of the route may be off by 1 m
        assert path_length_m(r.path) == pytest.approx(r.length_m, abs=1.2)
        start = drive.route.position(drive.distance(r.start_time - T0))
        assert path_length_m([r.path[0], start]) < 1.5


def test_without_a_fix_the_record_is_kept_and_flagged():
    records = record_drive(TreatmentDrive(T0, with_fix=False))
    assert records and all(r.flags & Flag.NO_FIX and r.path == () for r in records)
    account = MaterialAccount().add_all(records)
    assert account.total_lb == pytest.approx(sum(TreatmentDrive(T0).true_pounds().values()),
                                             rel=0.01)


def test_missing_inputs_are_flagged_and_place_nothing():
    segmenter = Segmenter(SegmenterConfig())
    n = 400
    done = segmenter.add_samples(T0, 400.0, [0.5] * n, [True] * n, [10.0] * n)
    done.append(segmenter.flush())
    assert sum(r.length_m for r in done) == pytest.approx(10.0 * (n - 1) / 400.0)
    for r in done:
        assert r.flags & Flag.RELAY_UNKNOWN and r.flags & Flag.TEMPERATURE_STALE
        assert r.flags & Flag.NO_FIX and not r.applicator_on and r.material_lb == 0.0
        assert r.decision == Decision.UNKNOWN and math.isnan(r.pavement_temp_c)


def test_relay_on_without_a_known_rate_counts_nothing_and_says_so():
    segmenter = Segmenter(SegmenterConfig())
    segmenter.relay.add(T0, RelayReading(on=True))
    done = segmenter.add_samples(T0, 400.0, [0.3] * 200, [True] * 200, [10.0] * 200)
    done.append(segmenter.flush())
    assert all(r.applicator_on and r.flags & Flag.RATE_UNKNOWN and r.material_lb == 0.0
               for r in done)


def test_an_unknown_relay_output_is_not_counted_as_spreading():
    segmenter = Segmenter(SegmenterConfig())
    segmenter.relay.add(T0, RelayReading(on=False, known=False))
    segmenter.add_command(T0, True, 'dry_salt', 300.0)
    done = segmenter.add_samples(T0, 400.0, [0.3] * 200, [True] * 200, [10.0] * 200)
    assert all(not r.applicator_on and r.flags & Flag.RELAY_UNKNOWN for r in done)


def test_bad_samples_are_skipped_and_a_gap_is_flagged():
    segmenter = Segmenter(SegmenterConfig(segment_length_m=1000.0))
    segmenter.add_samples(T0, 400.0, [0.5] * 4, [True] * 4, [10.0, math.nan, -1.0, 10.0])
    assert segmenter.rejected_samples == 2
    segmenter.add_samples(T0, 400.0, [0.5], [True], [10.0])  # time did not advance
    assert segmenter.rejected_samples == 3
    segmenter.add_samples(T0 + 2.0, 400.0, [0.5], [True], [10.0])  # 2 s without samples
    last = segmenter.flush()
    assert last.flags & Flag.SAMPLE_GAP
    assert last.length_m == pytest.approx(10.0 * 2.0)


def test_the_odometer_continues_a_shift():
    segmenter = Segmenter(SegmenterConfig(), start_distance_m=1234.5)
    done = segmenter.add_samples(T0, 400.0, [0.5] * 800, [True] * 800, [10.0] * 800)
    assert done[0].start_distance_m == 1234.5
    assert segmenter.odometer_m == pytest.approx(1234.5 + 10.0 * 799 / 400.0)


def test_a_longer_segment_length_gives_fewer_segments_with_the_same_totals(drive, records):
    longer = record_drive(drive, SegmenterConfig(segment_length_m=50.0))
    assert len(longer) < len(records) / 3
    a, b = MaterialAccount().add_all(records), MaterialAccount().add_all(longer)
    assert b.total_lb == pytest.approx(a.total_lb, rel=1e-9)
    assert b.distance_m == pytest.approx(a.distance_m, rel=1e-9)


@pytest.mark.parametrize('name', ['segment_length_m', 'max_segment_s', 'fix_timeout_s'])
@pytest.mark.parametrize('value', [0.0, -1.0, math.nan, math.inf])
def test_a_bad_setting_is_refused(name, value):
    with pytest.raises(ConfigurationError, match=name):
        SegmenterConfig(**{name: value})


def test_step_history_looks_up_late_values_and_prunes():
    history: StepHistory[str] = StepHistory()
    assert history.at(1.0) is None
    history.add(1.0, 'a')
    history.add(3.0, 'c')
    history.add(2.0, 'b')  # late
    assert [history.at(t).value for t in (1.0, 1.5, 2.0, 2.9, 3.0, 9.0)] == \
        ['a', 'a', 'b', 'b', 'c', 'c']
    assert history.at(2.5).age_s == pytest.approx(0.5)
    history.prune(2.5)
    assert history.at(1.5) is None and history.at(2.5).value == 'b'


def test_fix_track_interpolates_extrapolates_and_stops_at_gaps():
    track = FixTrack(timeout_s=1.0)
    track.add(10.0, 45.0, -93.0)
    track.add(10.5, 45.001, -93.0)
    track.add(10.5, 46.0, -93.0)        # not newer: ignored
    track.add(10.7, math.nan, -93.0)    # not finite: ignored
    assert track.position(10.25) == pytest.approx((45.0005, -93.0))
    assert track.position(11.0) == pytest.approx((45.002, -93.0))  # extrapolated
    assert track.position(11.6) is None
    assert track.position(9.5) == (45.0, -93.0)
    assert track.position(8.0) is None
    track.add(20.0, 45.01, -93.0)        # 9.5 s later: no interpolation across the gap
    assert track.position(15.0) is None
    assert track.fixes_between(10.0, 20.0) == [(45.001, -93.0)]
    assert np.isclose(track.position(19.5)[0], 45.01)

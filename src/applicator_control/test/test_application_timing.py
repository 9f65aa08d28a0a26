"""Command timing (§1.2.1, Table 1.1): material lands where the wheel measured."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from applicator_control.application_timing import (
    ApplicationScheduler,
    Odometer,
    TimingConfig,
    available_processing_time_s,
    table_1_1,
)
from applicator_control.errors import ConfigurationError, InvalidInputError
from snowplow_runtime.units import mph_to_mps

REPORT_TABLE_1_1 = [(20.0, 671), (30.0, 447), (40.0, 336), (50.0, 268)]


def test_table_1_1_is_reproduced_to_the_ms():
    assert table_1_1(6.0) == REPORT_TABLE_1_1


@pytest.mark.parametrize('length_m', [5.99, 6.01])
def test_table_1_1_pins_the_wheel_to_spreader_distance(length_m):
    assert table_1_1(length_m) != REPORT_TABLE_1_1


def test_available_time_rejects_zero_speed():
    assert available_processing_time_s(6.0, 12.0) == 0.5
    with pytest.raises(InvalidInputError):
        available_processing_time_s(6.0, 0.0)


def test_odometer_is_exact_for_piecewise_linear_speed():
    odometer = Odometer()
    for t in np.arange(0.0, 3.0, 0.25):
        odometer.add(float(t), 20.0 - 4.0 * float(t))  # 4 m/s² braking
    for t in (0.0, 0.1, 1.3, 2.75):
        assert odometer.distance_at(t) == pytest.approx(20.0 * t - 2.0 * t * t, abs=1e-12)
    # after the last sample (t = 2.75, v = 9) the speed is held
    assert odometer.distance_at(3.75) == pytest.approx(
        20.0 * 2.75 - 2.0 * 2.75**2 + 9.0, abs=1e-12
    )


def test_odometer_history_is_bounded():
    odometer = Odometer(history_s=1.0)
    for i in range(1001):
        odometer.add(0.01 * i, 10.0)
    assert odometer.distance_at(9.0) == pytest.approx(90.0, abs=1e-9)
    assert len(odometer._times) < 250
    with pytest.raises(InvalidInputError):
        odometer.distance_at(1.0)


@pytest.mark.parametrize(('t', 'v'), [(1.0, math.nan), (1.0, -0.1), (0.5, 1.0)])
def test_odometer_rejects_bad_samples(t, v):
    odometer = Odometer()
    odometer.add(0.9, 5.0)
    with pytest.raises(InvalidInputError):
        odometer.add(t, v)


def run_constant_speed(scheduler, speed, until, dt=0.001, edges=()):
    """Feed speed samples and poll every dt; submit (time, low_friction, wheel_time) edges."""
    pending = sorted(edges)
    released = []
    for i in range(round(until / dt) + 1):
        t = i * dt
        scheduler.add_speed(t, speed(t))
        while pending and pending[0][0] <= t + 1e-12:
            _, low, wheel = pending.pop(0)
            scheduler.submit_edge(low, t, wheel)
        released += scheduler.poll(t)
    return released


def test_edge_takes_effect_when_the_spreader_reaches_the_wheel_position():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    v = mph_to_mps(20.0)
    (on,) = run_constant_speed(scheduler, lambda t: v, 2.0, edges=[(1.2, True, 1.0)])
    assert on.on and not on.late and on.missed_m == 0.0
    # release L/V - response after the crossing: 1.0 + 0.671 - 0.1, to one 1 ms poll
    assert 1.0 + 6.0 / v - 0.1 <= on.release_time < 1.0 + 6.0 / v - 0.1 + 0.001
    assert on.effect_time == pytest.approx(on.release_time + 0.1, abs=1e-12)
    assert on.road_position_m == pytest.approx(v * 1.0, abs=1e-9)


def test_without_wheel_time_the_decision_time_is_used():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    v = mph_to_mps(20.0)
    (on,) = run_constant_speed(scheduler, lambda t: v, 2.0, edges=[(1.2, True, None)])
    assert 1.2 + 6.0 / v - 0.1 <= on.release_time < 1.2 + 6.0 / v - 0.1 + 0.001


def test_distance_is_integrated_while_braking():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    (on,) = run_constant_speed(scheduler, lambda t: 20.0 - 4.0 * t, 2.0, edges=[(1.05, True, 1.0)])
    # wheel at s(1) = 18 m; spreader there when 20 t - 2 t² = 24  ->  t = 5 - sqrt(13)
    exact = 5.0 - math.sqrt(13.0)
    assert on.effect_time == pytest.approx(exact, abs=0.003)
    naive = 1.0 + 6.0 / 16.0  # L / V at the crossing instant
    assert abs(on.effect_time - naive) > 0.015


def test_next_release_time_predicts_the_poll_that_releases():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    scheduler.add_speed(0.0, 15.0)
    assert scheduler.next_release_time(0.0) is None
    scheduler.submit_edge(True, 0.2, 0.1)
    predicted = scheduler.next_release_time(0.2)
    assert predicted == pytest.approx(0.1 + 6.0 / 15.0 - 0.1, abs=1e-12)
    assert scheduler.poll(predicted - 1e-6) == []
    assert [edge.on for edge in scheduler.poll(predicted)] == [True]
    scheduler.add_speed(1.0, 0.0)
    scheduler.submit_edge(False, 1.0, 1.0)
    assert scheduler.next_release_time(1.0) is None  # stopped: no arrival time


def test_too_fast_start_is_released_at_once_and_the_lost_length_counted():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    v = mph_to_mps(50.0)  # L/V = 268 ms < detector delay 300 ms + response 100 ms
    scheduler.add_speed(0.0, v)
    planned = scheduler.submit_edge(True, 1.3, 1.0)
    lost = v * 0.4 - 6.0
    assert planned.late and planned.missed_m == pytest.approx(lost, abs=1e-9)
    (on,) = scheduler.poll(1.3)
    assert on.on and on.late and on.release_time == 1.3
    assert on.missed_m == pytest.approx(lost, abs=1e-9)
    assert scheduler.cumulative_missed_m == pytest.approx(lost, abs=1e-9)
    # the end comes with a short delay: on time, so the spot's loss stays as it was
    end = scheduler.submit_edge(False, 3.05, 3.0)
    assert not end.late and end.overrun_m == 0.0
    assert scheduler.cumulative_missed_m == pytest.approx(lost, abs=1e-9)
    assert scheduler.cumulative_overrun_m == 0.0
    # a second late spot adds to the total
    scheduler.submit_edge(True, 5.3, 5.0)
    scheduler.submit_edge(False, 6.05, 6.0)
    assert scheduler.cumulative_missed_m == pytest.approx(2.0 * lost, abs=1e-9)


def test_spot_that_passed_entirely_counts_only_its_length():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    v = 25.0
    scheduler.add_speed(0.0, v)
    start = scheduler.submit_edge(True, 1.3, 1.0)  # spreader at 25*1.4 - 6 = 29 m; spot at 25 m
    assert start.missed_m == pytest.approx(4.0, abs=1e-9)
    end = scheduler.submit_edge(False, 1.34, 1.04)  # spot 25 .. 26 m, spreader at 30 m
    assert end.late and end.overrun_m == pytest.approx(4.0, abs=1e-9)
    assert scheduler.cumulative_missed_m == pytest.approx(1.0, abs=1e-9)
    assert scheduler.cumulative_overrun_m == pytest.approx(1.0, abs=1e-9)  # 29 .. 30 m
    assert [edge.on for edge in scheduler.poll(1.34)] == [True, False]


def test_late_end_edge_counts_overrun():
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    scheduler.add_speed(0.0, 20.0)
    scheduler.submit_edge(True, 1.05, 1.0)
    end = scheduler.submit_edge(False, 2.4, 2.0)
    assert end.late and end.overrun_m == pytest.approx(20.0 * 2.5 - 6.0 - 40.0, abs=1e-9)
    assert scheduler.cumulative_overrun_m == pytest.approx(4.0, abs=1e-9)
    assert scheduler.cumulative_missed_m == 0.0


def test_edge_order_is_enforced():
    scheduler = ApplicationScheduler()
    scheduler.add_speed(0.0, 10.0)
    with pytest.raises(InvalidInputError, match='alternate'):
        scheduler.submit_edge(False, 1.0)
    scheduler.submit_edge(True, 1.0, 0.9)
    with pytest.raises(InvalidInputError, match='alternate'):
        scheduler.submit_edge(True, 1.1)
    with pytest.raises(InvalidInputError, match='road order'):
        scheduler.submit_edge(False, 1.1, 0.8)
    with pytest.raises(InvalidInputError, match='after'):
        scheduler.submit_edge(False, 1.1, 1.2)


def test_bad_timing_config_is_rejected():
    with pytest.raises(ConfigurationError):
        TimingConfig(wheel_to_spreader_m=0.0)
    with pytest.raises(ConfigurationError):
        TimingConfig(response_s=-0.1)


@settings(max_examples=40, deadline=None)
@given(
    v0=st.floats(3.0, 25.0),
    accelerations=st.lists(st.floats(-3.0, 3.0), min_size=8, max_size=8),
    start=st.integers(20, 150),
    length=st.integers(1, 100),
    delays=st.tuples(st.integers(0, 5), st.integers(0, 5)),
)
def test_material_lands_on_the_measured_spot(v0, accelerations, start, length, delays):
    """Any speed profile: spreader position at effect time = wheel position of the edge."""
    dt, response, gap = 0.01, 0.1, 6.0
    n = 1200  # 12 s: at 1 m/s the spreader needs 6 s to reach a spot
    accel = np.repeat(accelerations, n // len(accelerations))
    speed = np.clip(v0 + np.concatenate([[0.0], np.cumsum(accel[:-1] * dt)]), 1.0, 30.0)
    truth = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * dt)])
    scheduler = ApplicationScheduler(TimingConfig(gap, response))
    end_decision = max(start + length + delays[1], start + delays[0] + 1)
    edges = {start + delays[0]: (True, start), end_decision: (False, start + length)}
    released = []
    for i in range(n):
        scheduler.add_speed(i * dt, float(speed[i]))
        if i in edges:
            low, wheel_index = edges[i]
            assert not scheduler.submit_edge(low, i * dt, wheel_index * dt).late
        released += [(round(edge.effect_time / dt), edge) for edge in scheduler.poll(i * dt)]
    assert [edge.on for _, edge in released] == [True, False]
    bound = 30.0 * dt + 0.5 * 3.0 * response**2 + 1e-9
    for effect_index, edge in released:
        assert truth[effect_index] - gap == pytest.approx(edge.road_position_m, abs=bound)
        assert truth[effect_index] - gap >= edge.road_position_m - 0.5 * 3.0 * response**2


def test_an_edge_at_the_previous_crossing_time_is_accepted_after_the_odometer_moved():
    """The controller's case: an OFF edge decided now (the odometer extrapolated at the
    latest speed), then slower speed samples for that instant, then an ON edge whose
    crossing the controller holds at the OFF edge's time."""
    scheduler = ApplicationScheduler(TimingConfig(6.0, 0.1))
    scheduler.add_speed(0.0, 10.0)
    scheduler.submit_edge(True, 0.5, 0.5)
    off = scheduler.submit_edge(False, 1.0, 1.0)  # 10 m, extrapolated at 10 m/s
    scheduler.add_speed(1.0, 6.0)  # the truck was braking: 8 m at t = 1 s
    on = scheduler.submit_edge(True, 1.2, 1.0)
    assert on.road_position_m == off.road_position_m  # not behind the OFF edge
    assert [edge.on for edge in scheduler.poll(3.0)] == [True, False, True]
    with pytest.raises(InvalidInputError, match='road order'):
        scheduler.submit_edge(False, 1.3, 0.99)  # an earlier crossing still is out of order

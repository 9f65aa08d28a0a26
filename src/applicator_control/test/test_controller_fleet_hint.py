"""Another truck's low-friction report as a hint to the controller: bounded like every ON.

A truck drives north at 10 m/s on a dry road (its own wheel measures μ 0.8, the detector
says high) at 10 °F; 6 m from wheel to spreader. Truck T7 reported a 10 m low-friction
segment 200–210 m up the road. The fix comes at 10 Hz from the wheel's position.
"""

from __future__ import annotations

import math
import re

import pytest

from applicator_control.application_timing import TimingConfig
from applicator_control.control_law import ControlLawConfig, SpotTreatmentControlLaw
from applicator_control.controller_core import Command, ControllerCore, Freshness
from applicator_control.errors import ConfigurationError, InvalidInputError
from applicator_control.fleet_hint import (
    FleetHint,
    HintBook,
    HintConfig,
    distance_to_path_m,
)
from applicator_control.operator_modes import Mode
from applicator_control.treatment_record.fix_track import EARTH_RADIUS_M, haversine_m
from snowplow_runtime.friction_decision import FrictionDecision
from snowplow_runtime.units import fahrenheit_to_celsius

STEP_S = 0.01
SPEED = 10.0
L_M, RESPONSE_S = 6.0, 0.1
LAT0, LON0 = 45.0, -93.0
SPOT_M = (200.0, 210.0)
HINTS = HintConfig(max_age_s=600.0, distance_m=15.0, fix_timeout_s=1.0)
START = 1000.0


def at(distance_m: float) -> tuple[float, float]:
    return LAT0 + math.degrees(distance_m / EARTH_RADIUS_M), LON0


def spot_hint(age_s: float = 60.0, truck: str = 'T7') -> FleetHint:
    return FleetHint(truck, START - age_s, (at(SPOT_M[0]), at(SPOT_M[1])), 0.2)


class Drive:
    """A ControllerCore fed as the nodes would, with the truck's distance up the road."""

    def __init__(self, hints: HintConfig | None = HINTS, mode: Mode = Mode.AUTOMATIC,
                 pavement_f: float = 10.0) -> None:
        kwargs = {} if hints is None else {'hints': hints}
        self.core = ControllerCore(SpotTreatmentControlLaw(ControlLawConfig()),
                                   TimingConfig(wheel_to_spreader_m=L_M,
                                                response_s=RESPONSE_S),
                                   Freshness(), mode=mode, **kwargs)
        self.t, self.d, self.speed = START, 0.0, SPEED
        self.celsius = fahrenheit_to_celsius(pavement_f)
        self.decision = FrictionDecision.HIGH
        self.sending = {'fix': True, 'temperature': True}
        self.commands: list[tuple[float, float, Command]] = []  # (t, distance, command)
        self._n = 0
        self.last_fix = -math.inf

    @property
    def on(self) -> bool:
        return bool(self.commands) and self.commands[-1][2].on \
            and self.commands[-1][2].valid_until > self.t

    def until(self, distance_m: float) -> None:
        while self.d < distance_m:
            self.run(STEP_S)

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / STEP_S)):
            self.t += STEP_S
            self.d += self.speed * STEP_S
            self._n += 1
            core = self.core
            if self._n % 10 == 0:
                core.on_estimate(self.t - 0.01, 0.8, self.speed >= 2.0)
                core.on_speed(self.t - 0.01, self.speed)
                core.on_decision(self.t - 0.01, self.decision, START)
                if self.sending['temperature']:
                    core.on_temperature(self.t, self.celsius)
                if self.sending['fix']:
                    core.on_fix(self.t, *at(self.d))
                    self.last_fix = self.t
            sent = core.step(self.t)
            if self._n % 20 == 0:
                sent += core.heartbeat(self.t)
            self.commands += [(self.t, self.d, c) for c in sent]

    def ons(self) -> list[tuple[float, float, Command]]:
        return [entry for entry in self.commands if entry[2].on]

    def first(self, on: bool, after: float = -math.inf) -> tuple[float, float]:
        return next((t, d) for t, d, c in self.commands if c.on == on and t > after)


def test_the_distance_to_a_path_is_to_its_nearest_point():
    path = (at(0.0), at(100.0))
    assert distance_to_path_m(at(50.0), path) == pytest.approx(0.0, abs=1e-6)
    assert distance_to_path_m(at(130.0), path) == pytest.approx(30.0, rel=1e-4)
    east = (LAT0 + math.degrees(50.0 / EARTH_RADIUS_M),
            LON0 + math.degrees(12.0 / (EARTH_RADIUS_M * math.cos(math.radians(LAT0)))))
    assert distance_to_path_m(east, path) == pytest.approx(12.0, rel=1e-3)
    assert distance_to_path_m(east, (at(50.0),)) == pytest.approx(
        haversine_m(east, at(50.0)), rel=1e-3)


def test_hints_are_off_by_default():
    assert not HintConfig().enabled and not Drive(hints=None).core.hints.config.enabled
    for hints, spreads in ((None, False), (HINTS, True)):
        drive = Drive(hints=hints)
        drive.core.on_hint(spot_hint())
        drive.until(260.0)
        assert bool(drive.ons()) is spreads


def test_a_hinted_spot_is_treated_where_it_is_timed_by_l_over_v_and_shown():
    drive = Drive()
    drive.core.on_hint(spot_hint(age_s=60.0))
    drive.until(SPOT_M[0] - 10.0)
    status = drive.core.status(drive.t)
    assert status.hint is not None and status.hint.hint.truck == 'T7'
    assert status.hint.distance_m == pytest.approx(10.0, abs=0.2)
    assert not drive.ons() and status.hint_active  # the ON edge waits for the spreader
    drive.until(SPOT_M[0])
    assert drive.on
    said = r'^spot treatment: fleet hint from truck T7, age (79|80) s, [0-9]+ m$'
    assert re.match(said, drive.ons()[0][2].reason) and re.match(said, drive.ons()[-1][2].reason)
    status = drive.core.status(drive.t)
    assert status.hint_active and status.command_on and re.match(said, status.reason)
    drive.until(260.0)
    assert not drive.on and not drive.core.status(drive.t).hint_active
    zone = (SPOT_M[0] - HINTS.distance_m, SPOT_M[1] + HINTS.distance_m)
    # the wheel enters/leaves the zone at a fix (every 1 m); the spreader, L behind it,
    # is switched there, the command leading it by the response time
    _, on_d = drive.first(True)
    _, off_d = drive.first(False, after=drive.first(True)[0])
    assert on_d + RESPONSE_S * SPEED - L_M == pytest.approx(zone[0], abs=1.5)
    assert off_d + RESPONSE_S * SPEED - L_M == pytest.approx(zone[1], abs=1.5)
    assert all(c.valid_until <= t + 0.5 + 1e-9 for t, _, c in drive.ons())


def test_a_hint_older_than_the_limit_is_not_used():
    drive = Drive()
    drive.core.on_hint(spot_hint(age_s=HINTS.max_age_s + 1.0))
    drive.until(260.0)
    assert not drive.ons()
    assert drive.core.status(drive.t).hint is None and len(drive.core.hints) == 0


def test_a_hint_that_ages_out_while_on_stops_at_once_and_leases_to_its_end():
    drive = Drive()
    # the wheel enters the zone at 185 m (t = START + 18.5 s); the hint ends at 20 s
    ends = START + 20.0
    drive.core.on_hint(spot_hint(age_s=HINTS.max_age_s - 20.0))
    drive.until(260.0)
    on_t, _ = drive.first(True)
    off_t, _ = drive.first(False, after=on_t)
    assert on_t < ends and ends <= off_t <= ends + STEP_S + 1e-9
    assert all(c.valid_until <= ends + 1e-9 for _, _, c in drive.ons())
    assert 'fleet hint from truck T7 ended (older than 600 s)' in \
        next(c.reason for t, _, c in drive.commands if t == off_t)
    assert not any(c.on for t, _, c in drive.commands if t > off_t)


def test_a_fix_gone_stale_while_on_stops_at_once():
    drive = Drive()
    drive.core.on_hint(spot_hint())
    drive.until(SPOT_M[0])
    assert drive.on
    drive.sending['fix'] = False
    last_fix = drive.last_fix
    drive.run(3.0)
    off_t, _ = drive.first(False, after=last_fix)
    assert off_t - last_fix == pytest.approx(HINTS.fix_timeout_s, abs=0.1 + STEP_S)
    assert 'fix stale' in next(c.reason for t, _, c in drive.commands if t == off_t)
    assert not any(c.on for t, _, c in drive.commands if t > off_t)


@pytest.mark.parametrize('fault', ['truck stopped', 'decision unknown', 'temperature silent'])
def test_a_fault_while_a_hint_drives_the_spreader_is_off_at_once(fault):
    drive = Drive()
    drive.core.on_hint(spot_hint())
    drive.until(SPOT_M[0])
    assert drive.on
    if fault == 'truck stopped':
        drive.speed = 0.0  # stands on the hinted spot: the estimate is invalid
    elif fault == 'decision unknown':
        drive.decision = FrictionDecision.UNKNOWN
    else:
        drive.sending['temperature'] = False
    began = drive.t
    drive.run(8.0)
    off_t, _ = drive.first(False, after=began)
    limit = 5.0 if fault == 'temperature silent' else 0.15
    assert off_t - began <= limit + 0.1
    assert not any(c.on for t, _, c in drive.commands if t > off_t)
    assert not drive.core.status(drive.t).hint_active


@pytest.mark.parametrize('mode', [Mode.ADVISORY, Mode.OFF])
def test_a_hint_does_not_spread_unless_the_mode_is_automatic(mode):
    drive = Drive(mode=mode)
    drive.core.on_hint(spot_hint())
    drive.until(SPOT_M[0] + 5.0)
    assert drive.commands and not drive.ons()
    status = drive.core.status(drive.t)
    assert status.hint is not None and not status.hint_active and status.would_apply


@pytest.mark.parametrize('mode', ['advisory', 'off'])
def test_leaving_automatic_while_a_hint_drives_the_spreader_is_off_at_once(mode):
    drive = Drive()
    drive.core.on_hint(spot_hint())
    drive.until(SPOT_M[0])
    assert drive.on
    left = drive.t
    result, commands = drive.core.set_mode(mode, 1, left)
    assert result.success and commands and not commands[-1].on
    drive.commands += [(left, drive.d, c) for c in commands]
    drive.until(SPOT_M[1])
    assert not drive.on and not any(c.on for t, _, c in drive.commands if t >= left)


def test_a_hint_on_warm_pavement_is_not_treated():
    drive = Drive(pavement_f=20.0)
    drive.core.on_hint(spot_hint())
    drive.until(260.0)
    assert not drive.ons()


def test_the_own_wheel_on_ice_takes_over_the_bound():
    """Where this truck's own detector finds the ice too, the hint's age no longer ends
    the spot: the own inputs lease it."""
    drive = Drive()
    drive.core.on_hint(spot_hint(age_s=HINTS.max_age_s - 22.0))
    drive.until(SPOT_M[0])
    drive.decision = FrictionDecision.LOW
    drive.run(3.0)  # past the hint's end at START + 22 s
    assert drive.t > START + 22.0 and drive.on
    assert not drive.core.status(drive.t).hint_active


def test_a_manual_blast_over_a_hinted_spot_keeps_its_own_bound():
    """A blast pressed while a hint drives the spreader is not cut by the hint's end."""
    drive = Drive()
    drive.core.on_hint(spot_hint(age_s=HINTS.max_age_s - 20.5))  # ends at START + 20.5 s
    drive.until(SPOT_M[0])
    assert drive.on and drive.core.status(drive.t).hint_active
    pressed = drive.t
    result, commands = drive.core.manual_blast(pressed)
    assert result.success and commands[-1].on
    drive.run(5.5)  # the blast: 5 s
    during = [c for t, _, c in drive.commands if pressed < t < pressed + 5.0 - STEP_S]
    assert during and all(c.on for c in during)
    assert drive.first(False, after=pressed)[0] == pytest.approx(pressed + 5.0, abs=STEP_S)


def test_bad_hints_and_settings_are_refused():
    with pytest.raises(ConfigurationError):
        HintConfig(max_age_s=-1.0)
    with pytest.raises(ConfigurationError):
        HintConfig(max_age_s=10.0, distance_m=0.0)
    book = HintBook(HINTS)
    with pytest.raises(InvalidInputError):
        book.add(FleetHint('T7', START, (), 0.2))
    with pytest.raises(InvalidInputError):
        book.add(FleetHint('T7', START, ((math.nan, LON0),), 0.2))
    assert len(book) == 0
    small = HintBook(HintConfig(max_age_s=10.0, max_hints=2))
    for age in (3.0, 1.0, 2.0):
        small.add(spot_hint(age_s=age))
    assert len(small) == 2
    small.on_fix(START, *at(SPOT_M[0]))
    assert small.nearest(START).age_s == pytest.approx(1.0)

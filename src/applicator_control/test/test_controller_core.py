"""The controller's state machine: every path to ON is bounded in time, the operator's too.

A truck 6 m of wheel-to-spreader behind its friction wheel at 10 m/s on ice at 10 °F;
the inputs arrive as the nodes would send them, at 40 Hz (estimates, speed) and 10 Hz
(decisions). Each case checks when the commands say OFF, and that an ON never carries
a lease beyond its inputs.
"""

from __future__ import annotations

import math

import pytest

from applicator_control.application_timing import TimingConfig
from applicator_control.control_law import ControlLawConfig, SpotTreatmentControlLaw
from applicator_control.controller_core import Command, ControllerCore, Freshness
from applicator_control.errors import ConfigurationError, UnknownNameError
from applicator_control.operator_modes import BlastConfig, Mode, parse_mode
from snowplow_runtime.friction_decision import FrictionDecision
from snowplow_runtime.units import fahrenheit_to_celsius

COLD_C = fahrenheit_to_celsius(10.0)
STEP_S = 0.01
FRESH = Freshness(estimate_s=0.5, decision_s=0.5, stall_s=0.5)


class Truck:
    """Feeds a ControllerCore with the inputs of a drive, one control step at a time."""

    def __init__(self, use_detector: bool = True) -> None:
        self.core = ControllerCore(SpotTreatmentControlLaw(ControlLawConfig()),
                                   TimingConfig(wheel_to_spreader_m=6.0, response_s=0.1),
                                   FRESH, use_detector=use_detector)
        self.t = 100.0
        self.speed = 10.0
        self.mu = 0.15
        self.decision = FrictionDecision.LOW
        self.change_time = self.t
        self.sending = {'estimate': True, 'decision': True, 'temperature': True}
        self.commands: list[tuple[float, Command]] = []
        self._step = 0

    @property
    def on(self) -> bool:
        """The newest command says ON and its lease has not run out."""
        if not self.commands:
            return False
        _, command = self.commands[-1]
        return command.on and command.valid_until > self.t

    def run(self, seconds: float, heartbeat_every: int = 20) -> None:
        for _ in range(round(seconds / STEP_S)):
            self.t += STEP_S
            self._step += 1
            core = self.core
            if self._step % 10 == 0:  # a 25 ms batch would do; 10 ms is simpler
                if self.sending['estimate']:
                    core.on_estimate(self.t - 0.01, self.mu, self.speed >= 2.0)
                    core.on_speed(self.t - 0.01, self.speed)
                if self.sending['temperature']:
                    core.on_temperature(self.t, COLD_C)
                if self.sending['decision']:
                    core.on_decision(self.t - 0.01, self.decision, self.change_time)
            sent = core.step(self.t)
            if self._step % heartbeat_every == 0:
                sent += core.heartbeat(self.t)
            for command in sent:
                if command.on:
                    assert command.valid_until <= self.t + FRESH.estimate_s + 1e-9
            self.commands += [(self.t, c) for c in sent]


def first_off_after(truck: Truck, t: float) -> float:
    return next(when for when, c in truck.commands if when >= t and not c.on)


def test_on_ice_the_applicator_goes_on_with_a_short_lease():
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    _, command = truck.commands[-1]
    assert command.rate is not None and command.reason.startswith('spot treatment')
    assert 0.0 < command.valid_until - truck.t <= FRESH.estimate_s


def test_a_truck_stopping_while_spreading_stops_the_applicator_at_once():
    """Below 2 m/s the estimate is invalid: a fault, so OFF now, not when the spreader
    reaches the spot (which at standstill never happens)."""
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    truck.speed = 0.0
    stopped = truck.t
    truck.run(60.0)
    assert not truck.on
    assert first_off_after(truck, stopped) - stopped <= 0.15
    assert not any(c.on for when, c in truck.commands if when > stopped + 0.15)


@pytest.mark.parametrize('silent', ['estimate', 'decision', 'temperature'])
def test_an_input_that_stops_coming_stops_the_applicator(silent):
    """The change detector killed during a spot (or the filter, or RoadWatch): the last
    input ages out and nothing renews the lease."""
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    truck.sending[silent] = False
    gone = truck.t
    truck.run(10.0)
    assert not truck.on
    limit = 5.0 if silent == 'temperature' else FRESH.decision_s
    assert first_off_after(truck, gone) - gone <= limit + 0.1


def test_an_unknown_decision_from_a_restarted_detector_is_off_at_once():
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    truck.decision = FrictionDecision.UNKNOWN
    restarted = truck.t
    truck.run(0.5)
    assert first_off_after(truck, restarted) - restarted <= 0.15
    assert 'decision unknown' in truck.core.decision.detail
    truck.decision, truck.change_time = FrictionDecision.LOW, truck.t
    truck.run(3.0)
    assert truck.on, 'a fresh low decision treats again'


def test_a_high_decision_is_placed_by_l_over_v_and_the_lease_never_outlives_the_inputs():
    truck = Truck()
    truck.run(3.0)
    truck.decision, truck.change_time = FrictionDecision.HIGH, truck.t
    crossed = truck.t
    truck.run(2.0)
    off = first_off_after(truck, crossed)
    assert off - crossed == pytest.approx(6.0 / 10.0 - 0.1, abs=0.03)  # L/V - response


def test_a_stalled_controller_does_not_resume_its_old_on():
    """SIGSTOP while ON, SIGCONT after 3 s with an OFF edge pending: the first step after
    the stall stops the applicator, and a heartbeat before it carries an expired lease
    that the relay refuses."""
    truck = Truck()
    truck.run(3.0)
    truck.decision, truck.change_time = FrictionDecision.HIGH, truck.t
    truck.run(0.1)  # the OFF edge is pending, the spreader still over the ice
    assert truck.on and truck.core.scheduler.pending
    truck.t += 3.0
    [beat] = truck.core.heartbeat(truck.t)
    assert not beat.on, 'the heartbeat after a stall must not repeat the old ON'
    commands = truck.core.step(truck.t)
    assert commands and not commands[-1].on
    assert 'clock went forward' in truck.core.last_jump


def test_the_clock_going_back_stops_and_restarts_control():
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    truck.t -= 60.0
    truck.change_time = truck.t
    commands = truck.core.step(truck.t)
    assert commands and not commands[-1].on and commands[-1].late
    assert 'clock went back' in truck.core.last_jump
    truck.run(3.0)
    assert truck.on, 'control resumes on the new time line'


def test_a_parameter_change_during_a_spot_keeps_every_on_leased():
    truck = Truck()
    truck.run(3.0)
    truck.core.replace_law(SpotTreatmentControlLaw(ControlLawConfig(mu_on=0.5, mu_off=0.55)))
    truck.decision = FrictionDecision.UNKNOWN  # the detector restarts with the change
    changed = truck.t
    truck.run(1.0)
    assert first_off_after(truck, changed) - changed <= 0.15


def test_without_the_detector_the_thresholds_decide_and_the_lease_holds():
    truck = Truck(use_detector=False)
    truck.sending['decision'] = False
    truck.run(3.0)
    assert truck.on
    truck.sending['estimate'] = False
    gone = truck.t
    truck.run(2.0)
    assert first_off_after(truck, gone) - gone <= FRESH.estimate_s + 0.1


def test_no_lease_without_inputs():
    core = ControllerCore(SpotTreatmentControlLaw(), TimingConfig(), FRESH)
    assert core.lease_end(0.0) == -math.inf
    [beat] = core.heartbeat(0.0)
    assert not beat.on and beat.valid_until == 0.0


# --- the operator: modes and the manual blast ---------------------------------------
BLAST_S = 5.0


def press(truck: Truck) -> None:
    result, commands = truck.core.manual_blast(truck.t)
    assert result.success, result.message
    truck.commands += [(truck.t, c) for c in commands]


def choose(truck: Truck, mode: str, request_id: int) -> None:
    result, commands = truck.core.set_mode(mode, request_id, truck.t)
    assert result.success, result.message
    truck.commands += [(truck.t, c) for c in commands]


def dry(truck: Truck) -> None:
    truck.mu, truck.decision, truck.change_time = 0.9, FrictionDecision.HIGH, truck.t


def test_advisory_runs_the_law_and_keeps_the_commands_off():
    truck = Truck()
    choose(truck, 'advisory', 1)
    truck.run(3.0)
    assert truck.commands and not any(c.on for _, c in truck.commands)
    status = truck.core.status(truck.t)
    assert status.mode is Mode.ADVISORY and status.would_apply and not status.command_on
    assert 'would treat here' in status.reason and status.rate is not None
    dry(truck)
    truck.run(2.0)
    assert not truck.core.status(truck.t).would_apply


def test_leaving_automatic_during_a_spot_is_off_at_once_and_coming_back_treats_again():
    truck = Truck()
    truck.run(3.0)
    assert truck.on
    for mode, request_id in (('advisory', 1), ('off', 2)):
        choose(truck, 'automatic', request_id + 10)
        truck.run(3.0)
        assert truck.on
        left = truck.t
        choose(truck, mode, request_id)
        assert not truck.on and first_off_after(truck, left) == left
        truck.run(2.0)
        assert not any(c.on for when, c in truck.commands if when > left)
        assert truck.core.status(truck.t).reason.startswith(
            'mode off' if mode == 'off' else 'advisory: would treat here')
    assert truck.core.counts.mode_changes == 3


def test_a_manual_blast_on_a_dry_road_ends_by_itself_and_every_on_is_leased_to_its_end():
    truck = Truck()
    dry(truck)
    truck.run(2.0)
    assert not truck.on
    pressed = truck.t
    press(truck)
    assert truck.on
    truck.run(BLAST_S + 2.0)
    assert not truck.on
    ended = next(when for when, c in truck.commands if when > pressed and not c.on)
    assert ended - pressed == pytest.approx(BLAST_S, abs=0.011)
    ons = [(when, c) for when, c in truck.commands if when >= pressed and c.on]
    assert len(ons) >= BLAST_S / 0.2 - 1, 'the heartbeat renews the blast'
    for when, c in ons:
        assert c.valid_until <= min(pressed + BLAST_S, when + FRESH.estimate_s) + 1e-9
        assert c.reason.startswith('manual blast')
    assert not any(c.on for when, c in truck.commands if when > ended)
    assert truck.core.status(truck.t).reason == 'stop: manual blast ended'


def test_a_blast_ignores_a_sensor_fault_but_a_silent_controller_lets_its_lease_run_out():
    truck = Truck()
    press(truck)
    truck.sending['estimate'] = truck.sending['temperature'] = False
    truck.run(3.0)
    assert truck.on, 'a fault of the sensors does not stop what the driver asked for'
    _, last = truck.commands[-1]
    assert 0.0 < last.valid_until - truck.t <= FRESH.estimate_s
    truck.t += 1.0  # the controller stopped: nothing renews the lease
    assert last.valid_until < truck.t


def test_a_blast_in_advisory_spreads_and_in_off_is_refused():
    truck = Truck()
    dry(truck)
    choose(truck, 'advisory', 1)
    press(truck)
    truck.run(1.0)
    assert truck.on
    choose(truck, 'off', 2)
    assert not truck.on and not truck.core.blasting
    result, commands = truck.core.manual_blast(truck.t)
    assert not result.success and not commands and 'mode is off' in result.message
    assert truck.core.counts.blast_presses == 2 and truck.core.counts.blasts_refused == 1


def test_a_second_press_starts_the_blast_again_and_a_clock_jump_stops_it():
    truck = Truck()
    dry(truck)
    press(truck)
    truck.run(3.0)
    press(truck)
    truck.run(BLAST_S - 0.5)
    assert truck.on and truck.core.status(truck.t).blast_remaining_s == pytest.approx(0.5)
    truck.t -= 30.0
    commands = truck.core.step(truck.t)
    assert commands and not commands[-1].on and not truck.core.blasting


def test_a_repeated_request_id_is_answered_once_and_applied_once():
    truck = Truck()
    first, _ = truck.core.set_mode('advisory', 7, truck.t)
    again, _ = truck.core.set_mode('advisory', 7, truck.t)
    assert first.success and again.success and again.duplicate and not first.duplicate
    late, _ = truck.core.set_mode('off', 7, truck.t)  # a stale retry under a used id
    assert late.duplicate and truck.core.mode is Mode.ADVISORY
    bad, _ = truck.core.set_mode('manual', 8, truck.t)
    assert not bad.success and 'unknown mode' in bad.message
    counts = truck.core.counts
    assert (counts.mode_changes, counts.mode_requests, counts.duplicate_requests,
            counts.rejected_requests) == (1, 2, 2, 1)
    assert truck.core.status(truck.t).last_request_id == 8


def test_mode_names_and_blast_bounds_are_checked():
    assert parse_mode(' Advisory ') is Mode.ADVISORY
    with pytest.raises(UnknownNameError, match='automatic, advisory, off'):
        parse_mode('auto')
    for bad in (0.0, 10.5):
        with pytest.raises(ConfigurationError):
            BlastConfig(duration_s=bad)
    BlastConfig(duration_s=10.0)

"""The applicator controller's state machine (report §3.2, Table 1.1), without ROS.

It keeps the newest friction estimate, low-friction decision, pavement temperature and
speed with their stamps, evaluates `SpotTreatmentControlLaw` every control step and
turns its output into relay commands:

* a change of friction or temperature is a road edge, placed by L/V through
  `ApplicationScheduler` so the material lands where the wheel measured;
* a fault (an input missing, stale, unknown or invalid) switches OFF at once and clears
  the schedule: a fault OFF never waits for the spreader to reach a road position;
* every ON carries a lease (`Command.valid_until`) that ends when the first of the
  inputs it was decided on would go stale, so no command outlives its inputs;
* the clock going back, or a step longer than `stall_s` between two control steps (a
  stalled process, a /clock jump), stops the applicator and restarts the law and the
  schedule on the new time line.

Times are the node's clock in seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from applicator_control.application_timing import ApplicationScheduler, TimingConfig
from applicator_control.control_law import (
    ControlDecision,
    ControlInputs,
    Reason,
    SpotTreatmentControlLaw,
)
from applicator_control.errors import ConfigurationError, InvalidInputError
from applicator_control.rate_table import RateEntry
from snowplow_runtime.friction_decision import FrictionDecision


@dataclass(frozen=True)
class Freshness:
    """How old each input may be before it no longer counts (s), and the longest step
    between two control steps before control restarts."""

    estimate_s: float = 0.5
    decision_s: float = 0.5
    stall_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ('estimate_s', 'decision_s', 'stall_s'):
            if not getattr(self, name) > 0.0:
                raise ConfigurationError(f'freshness {name} must be > 0')


@dataclass(frozen=True)
class Command:
    """A command for the relay: ON until `valid_until` unless renewed."""

    on: bool
    effect_time: float
    valid_until: float
    """End of the ON's lease; 0 for an OFF."""
    late: bool
    lost_length_m: float
    reason: str
    rate: RateEntry | None


@dataclass(frozen=True)
class _Estimate:
    t: float  # the newest sample of the batch
    mu: float
    valid: bool


@dataclass(frozen=True)
class _Decision:
    stamp: float
    decision: FrictionDecision
    change_time: float
    reason: str


@dataclass(frozen=True)
class _Temperature:
    stamp: float
    celsius: float


class ControllerCore:
    """Inputs, their freshness, the law, the L/V schedule and the lease of every ON."""

    def __init__(self, law: SpotTreatmentControlLaw, timing: TimingConfig,
                 freshness: Freshness | None = None, use_detector: bool = True) -> None:
        self.law = law
        self._timing = timing
        self._fresh = freshness or Freshness()
        self._use_detector = use_detector
        self._estimate: _Estimate | None = None
        self._decision_in: _Decision | None = None
        self._temperature: _Temperature | None = None
        self._last_now = -math.inf
        self.clock_jumps = 0
        """Restarts of the time line (the clock went back or forward)."""
        self.last_jump = ''
        self.late_edges = 0
        self._restart_control()

    # --- inputs ----------------------------------------------------------------------
    def replace_law(self, law: SpotTreatmentControlLaw) -> None:
        """New law parameters: its latches start cleared, so the next edge is fresh."""
        self.law = law

    def on_estimate(self, t: float, mu: float, valid: bool) -> None:
        """The newest sample of a friction estimate batch, acquired at `t`."""
        self._estimate = _Estimate(t, mu, valid)

    def on_decision(self, stamp: float, decision: FrictionDecision, change_time: float,
                    reason: str = '') -> None:
        """The detector's decision, about the sample acquired at `stamp`."""
        self._decision_in = _Decision(stamp, decision, change_time, reason)

    def on_temperature(self, stamp: float, celsius: float) -> None:
        self._temperature = _Temperature(stamp, celsius)

    def on_speed(self, t: float, speed_mps: float) -> None:
        """A vehicle speed sample; InvalidInputError for NaN, negative or out of order."""
        self._scheduler.add_speed(t, speed_mps)

    # --- state -----------------------------------------------------------------------
    @property
    def decision(self) -> ControlDecision | None:
        """The law's output at the last step."""
        return self._decision

    @property
    def scheduler(self) -> ApplicationScheduler:
        return self._scheduler

    @property
    def wheel_on(self) -> bool:
        """The decision at the wheel (what the schedule will bring to the spreader)."""
        return self._wheel_on

    @property
    def command_on(self) -> bool:
        """The last command released to the relay."""
        return self._command_on

    def lease_end(self, now: float) -> float:
        """When an ON decided on the current inputs must end: the first input to go stale
        (never later than `estimate_s` from now)."""
        est, temp, dec = self._estimate, self._temperature, self._decision_in
        if est is None or temp is None or (self._use_detector and dec is None):
            return -math.inf
        ends = [est.t + self._fresh.estimate_s, temp.stamp + self.law.config.max_temp_age_s,
                now + self._fresh.estimate_s]
        if self._use_detector and dec is not None:
            ends.append(dec.stamp + self._fresh.decision_s)
        return min(ends)

    # --- control ---------------------------------------------------------------------
    def step(self, now: float) -> list[Command]:
        """One control step at `now`: the commands to send, in order."""
        commands = self._check_clock(now)
        decision = self.law.step(self._inputs(now))
        self._decision = decision
        if decision.apply:
            self._rate = decision.rate
        if decision.alert:
            commands += self._fault_off(now, decision)
        elif decision.apply != self._wheel_on:
            commands += self._submit_edge(decision, now)
        for edge in self._scheduler.poll(now):
            self._command_on = edge.on
            self._reason = _edge_reason(edge.on, decision)
            if edge.late:
                self.late_edges += 1
            commands.append(self._command(edge.on, edge.effect_time, now, edge.late,
                                          edge.missed_m + edge.overrun_m))
        return commands

    def heartbeat(self, now: float) -> list[Command]:
        """The current command with its lease renewed from the current inputs; an ON
        whose inputs have gone stale since the last step is switched OFF instead."""
        if self._command_on and self.lease_end(now) <= now:
            return self._stop(now, 'stop: lease expired: an input went stale', late=False)
        return [self._command(self._command_on, now, now, False, 0.0)]

    def _inputs(self, now: float) -> ControlInputs:
        est, temp = self._estimate, self._temperature
        mu, mu_valid, detail = math.nan, False, 'no friction estimate'
        if est is not None:
            mu = est.mu
            age = now - est.t
            mu_valid = est.valid and age <= self._fresh.estimate_s
            detail = 'friction estimate invalid' if not est.valid else \
                f'friction estimate {age:.3f} s old > {self._fresh.estimate_s} s'
        low_friction = None
        if self._use_detector:
            low_friction, problem = self._detector_decision(now)
            if problem and mu_valid:
                mu_valid, detail = False, problem
        pavement, temp_age = (None, math.inf) if temp is None else \
            (temp.celsius, now - temp.stamp)
        return ControlInputs(t=now, mu=mu, mu_valid=mu_valid, pavement_temp_c=pavement,
                             temp_age_s=temp_age, low_friction=low_friction,
                             invalid_detail=detail)

    def _detector_decision(self, now: float) -> tuple[bool, str]:
        """(low friction, why the decision cannot be used or '')."""
        dec = self._decision_in
        if dec is None:
            return False, 'no friction decision'
        age = now - dec.stamp
        if age > self._fresh.decision_s:
            return False, f'friction decision {age:.3f} s old > {self._fresh.decision_s} s'
        if dec.decision is FrictionDecision.UNKNOWN:
            return False, f'friction decision unknown ({dec.reason or "no reason given"})'
        return dec.decision is FrictionDecision.LOW, ''

    def _check_clock(self, now: float) -> list[Command]:
        last, self._last_now = self._last_now, now
        if math.isnan(now):
            raise InvalidInputError('control step at a NaN time')
        if now < last:
            what = f'clock went back {last - now:.3f} s'
        elif last > 0.0 and now - last > self._fresh.stall_s:  # 0: no /clock yet
            what = (f'clock went forward {now - last:.3f} s (a /clock jump, or this node '
                    'was not running)')
        else:
            return []
        self.clock_jumps += 1
        self.last_jump = f'{what}: applicator stopped, control restarted'
        self.law.reset()
        self._estimate = self._temperature = self._decision_in = None  # the old time line
        self._restart_control()
        self._reason = f'stop: {self.last_jump}'
        return [self._command(False, now, now, True, 0.0)]

    def _restart_control(self) -> None:
        self._scheduler = ApplicationScheduler(self._timing)
        self._wheel_on = self._command_on = False
        self._last_edge_time = -math.inf
        self._rate: RateEntry | None = None
        self._decision: ControlDecision | None = None
        self._reason = 'start-up: off'

    def _fault_off(self, now: float, decision: ControlDecision) -> list[Command]:
        """A fault: OFF at once, whatever the schedule holds."""
        if not (self._wheel_on or self._command_on or self._scheduler.pending):
            return []
        return self._stop(now, _edge_reason(False, decision), late=False)

    def _stop(self, now: float, reason: str, late: bool) -> list[Command]:
        """OFF now; the schedule's pending edges are dropped."""
        self._scheduler.cancel_pending()
        self._wheel_on = self._command_on = False
        self._last_edge_time = -math.inf
        self._reason = reason
        return [self._command(False, now, now, late, 0.0)]

    def _submit_edge(self, decision: ControlDecision, now: float) -> list[Command]:
        """Hand a wheel-side edge to the scheduler, timed from when the wheel crossed it."""
        wheel_time = now
        dec = self._decision_in
        caused_by_friction = decision.reason in (Reason.APPLY, Reason.FRICTION_OK)
        if caused_by_friction and dec is not None \
                and (dec.decision is FrictionDecision.LOW) == decision.apply:
            wheel_time = min(now, dec.change_time)
        wheel_time = max(wheel_time, self._last_edge_time)  # edges stay in road order
        problem = ''
        for crossed in dict.fromkeys((wheel_time, now)):  # the crossing, else the decision
            try:
                self._scheduler.submit_edge(decision.apply, now, wheel_time=crossed)
            except InvalidInputError as error:
                problem = str(error)
                continue
            self._wheel_on = decision.apply
            self._last_edge_time = crossed
            return []
        if decision.apply:  # no usable speed yet: the spot cannot be placed; retried
            self._reason = f'waiting: cannot time the application ({problem})'
            return []
        return self._stop(now, f'stop: cannot time the stop ({problem})', late=True)

    def _command(self, on: bool, effect_time: float, now: float, late: bool,
                 lost_length_m: float) -> Command:
        return Command(on=on, effect_time=effect_time,
                       valid_until=self.lease_end(now) if on else 0.0, late=late,
                       lost_length_m=lost_length_m, reason=self._reason,
                       rate=self._rate if on else None)


def _edge_reason(on: bool, decision: ControlDecision) -> str:
    if on:
        return f'spot treatment: {decision.detail}'
    return f'stop: {decision.reason.value}: {decision.detail}'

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
  schedule on the new time line;
* the operator's mode (`operator_modes.Mode`) decides whether the law's output reaches
  the relay; a manual blast spreads for a bounded time whatever the law says, each of its
  ONs leased to the blast's end and at most `BlastConfig.lease_s` ahead;
* off by default, another truck's low-friction report (`fleet_hint.HintBook`) counts as
  low friction at the wheel while the truck's fix is on the reported spot: its edges are
  timed by L/V like the others, every input fault still switches OFF, and an ON it drives
  is leased to the hint's age limit and the fix's timeout, stopped at once when either ends.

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
from applicator_control.errors import ConfigurationError, InvalidInputError, UnknownNameError
from applicator_control.fleet_hint import FleetHint, HintBook, HintConfig, HintMatch
from applicator_control.operator_modes import (
    BlastConfig,
    Mode,
    OperatorCounts,
    RequestLedger,
    RequestResult,
    parse_mode,
)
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
class OperatorStatus:
    """What the cab shows: the mode, what the law would do and what the relay is told."""

    mode: Mode
    would_apply: bool
    command_on: bool
    reason: str
    blast_remaining_s: float
    last_request_id: int
    rate: RateEntry | None
    hint: HintMatch | None = None
    """The nearest usable fleet hint at the last step."""
    hint_active: bool = False
    """The spreading (pending or on) is driven by a fleet hint."""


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
                 freshness: Freshness | None = None, use_detector: bool = True,
                 mode: Mode = Mode.AUTOMATIC, blast: BlastConfig | None = None,
                 hints: HintConfig | None = None) -> None:
        self.law = law
        self.hints = HintBook(hints or HintConfig())
        self._mode = mode
        self._blast = blast or BlastConfig()
        self._ledger = RequestLedger()
        self.counts = OperatorCounts()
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

    def on_fix(self, stamp: float, lat: float, lon: float) -> None:
        """The truck's GNSS fix (only the fleet hint uses it)."""
        self.hints.on_fix(stamp, lat, lon)

    def on_hint(self, hint: FleetHint) -> None:
        """Another truck's low-friction report; ignored while hints are off."""
        self.hints.add(hint)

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

    @property
    def mode(self) -> Mode:
        return self._mode

    @property
    def blasting(self) -> bool:
        """A manual blast is under way (until the step or heartbeat that ends it)."""
        return self._blast_end > -math.inf

    def command_lease(self, now: float) -> float:
        """End of the lease an ON sent now would carry."""
        if self.blasting:
            return min(self._blast_end, now + self._blast.lease_s)
        return self.lease_end(now)

    def status(self, now: float) -> OperatorStatus:
        decision = self._decision
        would_apply = decision is not None and decision.apply
        if self.blasting or self._mode is Mode.AUTOMATIC:
            reason = self._reason
        elif self._mode is Mode.OFF:
            reason = 'mode off: no application'
        elif decision is None:
            reason = 'advisory: no decision yet'
        elif would_apply:
            reason = f'advisory: would treat here: {decision.detail}'
        else:
            reason = f'advisory: {decision.reason.value}: {decision.detail}'
        return OperatorStatus(
            mode=self._mode, would_apply=would_apply, command_on=self._command_on,
            reason=reason, blast_remaining_s=max(0.0, self._blast_end - now),
            last_request_id=self._ledger.last_id,
            rate=decision.rate if would_apply else None, hint=self._hint,
            hint_active=self._hint_spot is not None)

    # --- the operator ----------------------------------------------------------------
    def set_mode(self, name: str, request_id: int, now: float
                 ) -> tuple[RequestResult, list[Command]]:
        """Request `name` as the mode; a leaving of `automatic` stops a spot at once
        (a blast under way goes on, except into `off`). A repeated `request_id` gets its
        first answer and changes nothing."""
        repeated = self._ledger.answered(request_id)
        if repeated is not None:
            self.counts.duplicate_requests += 1
            return repeated, []
        self.counts.mode_requests += 1
        commands: list[Command] = []
        try:
            mode = parse_mode(name)
        except UnknownNameError as error:
            self.counts.rejected_requests += 1
            result = RequestResult(False, str(error), self._mode)
        else:
            if mode is self._mode:
                result = RequestResult(True, f'mode already {mode.value}', mode)
            else:
                old, self._mode = self._mode, mode
                self.counts.mode_changes += 1
                result = RequestResult(True, f'mode {old.value} -> {mode.value}', mode)
                commands = self._leave_automatic(now, mode)
        self._ledger.remember(request_id, result)
        return result, commands

    def manual_blast(self, now: float) -> tuple[RequestResult, list[Command]]:
        """One press: ON for `BlastConfig.duration_s` from now, whatever the friction
        (a press during a blast starts it again from now). Refused in mode `off`."""
        self.counts.blast_presses += 1
        if self._mode is Mode.OFF:
            self.counts.blasts_refused += 1
            return RequestResult(False, 'manual blast refused: mode is off', self._mode), []
        self._scheduler.cancel_pending()
        self._wheel_on = False
        self._last_edge_time = -math.inf
        self._hint_spot = None  # the blast's own bound replaces the hint's
        self._blast_end = now + self._blast.duration_s
        self._command_on = True
        self._reason = (f'manual blast: {self._blast.duration_s:g} s '
                        f'(press {self.counts.blast_presses})')
        return (RequestResult(True, self._reason, self._mode),
                [self._command(True, now, now, False, 0.0)])

    def _leave_automatic(self, now: float, mode: Mode) -> list[Command]:
        if mode is Mode.OFF and self.blasting:
            self._blast_end = -math.inf
            return self._stop(now, 'stop: mode off', late=False)
        if mode is Mode.AUTOMATIC or self.blasting:
            return []
        self.law.reset()  # back in automatic, the next spot starts fresh
        if self._wheel_on or self._command_on or self._scheduler.pending:
            return self._stop(now, f'stop: mode {mode.value}', late=False)
        return []

    def _end_blast(self, now: float) -> list[Command]:
        self._blast_end = -math.inf
        return self._stop(now, 'stop: manual blast ended', late=False)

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
        if self._hint_spot is not None:
            ends.append(self.hints.end_of(self._hint_spot.hint))
        return min(ends)

    # --- control ---------------------------------------------------------------------
    def step(self, now: float) -> list[Command]:
        """One control step at `now`: the commands to send, in order."""
        commands = self._check_clock(now)
        self._hint = self.hints.nearest(now)
        if self._hint_spot is not None and now >= self.hints.end_of(self._hint_spot.hint):
            commands += self._hint_expired(now)
        own_low = self._own_low(now)
        decision = self.law.step(self._inputs(now, own_low))
        self._decision = decision
        if decision.apply:
            self._rate = decision.rate
        if self.blasting:
            return commands + (self._end_blast(now) if now >= self._blast_end else [])
        if self._mode is not Mode.AUTOMATIC:
            return commands
        if own_low:
            self._hint_spot = None  # the own wheel finds it too: its inputs bound the ON
        elif self._hint is not None and decision.apply and not decision.alert:
            self._hint_spot = self._hint
        if decision.alert:
            commands += self._fault_off(now, decision)
        elif decision.apply != self._wheel_on:
            commands += self._submit_edge(decision, now)
        for edge in self._scheduler.poll(now):
            self._command_on = edge.on
            self._reason = f'spot treatment: {self._hint_spot.describe(now)}' \
                if edge.on and self._hint_spot is not None else _edge_reason(edge.on, decision)
            if edge.late:
                self.late_edges += 1
            commands.append(self._command(edge.on, edge.effect_time, now, edge.late,
                                          edge.missed_m + edge.overrun_m))
        if self._hint_spot is not None:
            if not (self._command_on or self._wheel_on or self._scheduler.pending):
                self._hint_spot = None  # the hinted spot is behind the spreader
            elif self._command_on:
                self._reason = f'spot treatment: {self._hint_spot.describe(now)}'
        return commands

    def _own_low(self, now: float) -> bool:
        """This truck's own inputs say low friction (the detector's fresh LOW, or μ below
        the law's threshold without the detector)."""
        if self._use_detector:
            low, problem = self._detector_decision(now)
            return low and not problem
        est = self._estimate
        return est is not None and est.valid and now - est.t <= self._fresh.estimate_s \
            and est.mu < self.law.config.mu_on

    def _hint_expired(self, now: float) -> list[Command]:
        """The hint that drives the spreading is too old or the fix went stale: OFF at
        once (the law restarts, so its minimum on-time does not switch it on again)."""
        spot = self._hint_spot
        why = 'fix stale' if self.hints.fix_expiry() <= now else \
            f'older than {self.hints.config.max_age_s:g} s'
        self.law.reset()
        return self._stop(now, f'stop: fleet hint from truck {spot.hint.truck} ended ({why})',
                          late=False)

    def heartbeat(self, now: float) -> list[Command]:
        """The current command with its lease renewed from the current inputs; an ON
        whose inputs have gone stale since the last step is switched OFF instead; so is
        a manual blast that has run its time."""
        if self.blasting:
            if now >= self._blast_end:
                return self._end_blast(now)
            return [self._command(True, now, now, False, 0.0)]
        if self._hint_spot is not None and now >= self.hints.end_of(self._hint_spot.hint):
            return self._hint_expired(now)
        if self._command_on and self.lease_end(now) <= now:
            return self._stop(now, 'stop: lease expired: an input went stale', late=False)
        return [self._command(self._command_on, now, now, False, 0.0)]

    def _inputs(self, now: float, own_low: bool) -> ControlInputs:
        """The law's inputs; a usable fleet hint makes friction low at the wheel, never
        valid (a missing or stale input stays a fault)."""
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
        if self._hint is not None and not own_low:
            low_friction = True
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
        self.hints.clear()
        self._restart_control()
        self._reason = f'stop: {self.last_jump}'
        return [self._command(False, now, now, True, 0.0)]

    def _restart_control(self) -> None:
        self._scheduler = ApplicationScheduler(self._timing)
        self._wheel_on = self._command_on = False
        self._blast_end = -math.inf
        self._last_edge_time = -math.inf
        self._rate: RateEntry | None = None
        self._decision: ControlDecision | None = None
        self._hint: HintMatch | None = None
        self._hint_spot: HintMatch | None = None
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
        self._hint_spot = None
        self._reason = reason
        return [self._command(False, now, now, late, 0.0)]

    def _submit_edge(self, decision: ControlDecision, now: float) -> list[Command]:
        """Hand a wheel-side edge to the scheduler, timed from when the wheel crossed it."""
        wheel_time = now
        dec = self._decision_in
        caused_by_friction = decision.reason in (Reason.APPLY, Reason.FRICTION_OK)
        if self._hint_spot is not None:  # the hinted spot's edge: where the fix was
            wheel_time = min(now, self._hint_spot.fix_stamp)
        elif caused_by_friction and dec is not None \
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
                       valid_until=self.command_lease(now) if on else 0.0, late=late,
                       lost_length_m=lost_length_m, reason=self._reason,
                       rate=self._rate if on else None)


def _edge_reason(on: bool, decision: ControlDecision) -> str:
    if on:
        return f'spot treatment: {decision.detail}'
    return f'stop: {decision.reason.value}: {decision.detail}'

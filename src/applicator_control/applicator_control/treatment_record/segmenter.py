"""Cuts the drive into road segments and accounts for the material placed on each.

Road distance is the integral of the sampled speed over the sample times (trapezoidal,
so a gap of lost samples is bridged by the speeds either side; never the GNSS track,
which may be missing). A segment ends after `segment_length_m` of road, after
`max_segment_s`, and whenever the state changes: the relay's real output, the
low-friction decision, the material or the rate. The inputs other than the samples are
stamped step functions looked up at each sample's time. The pounds placed on a segment
are rate × lane length × share of the segment treated, the treated share being the road
driven while the relay read back ON; the spreader treats the truck's lane (MnDOT rates
are per lane-mile, report appendix).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum, IntFlag
import math

from applicator_control.errors import ConfigurationError
from applicator_control.treatment_record.fix_track import FixTrack, LatLon
from applicator_control.treatment_record.step_history import StepHistory
from snowplow_runtime.units import METRES_PER_MILE


class Decision(IntEnum):
    """The change detector's low-friction decision (FrictionDecision.DECISION_*)."""

    UNKNOWN = 0
    HIGH = 1
    LOW = 2


class Flag(IntFlag):
    """Quality of a segment's inputs; 0 = every input was good throughout."""

    NO_FIX = 1                # no GNSS position at the start or the end: no geometry
    ESTIMATE_INVALID = 2      # some friction samples were invalid (mu from the others)
    TEMPERATURE_STALE = 4     # a pavement or air temperature was missing or too old
    RELAY_UNKNOWN = 8         # the relay state was missing, too old or OUTPUT_UNKNOWN
    RATE_UNKNOWN = 16         # the relay was ON without an ON command known: 0 lb counted
    SAMPLE_GAP = 32           # friction samples were missing: distance bridged over the gap


@dataclass(frozen=True)
class SegmenterConfig:
    """How the road is cut and when an input counts as stale."""

    segment_length_m: float = 10.0
    max_segment_s: float = 30.0
    temperature_timeout_s: float = 5.0
    state_timeout_s: float = 1.0          # relay state and decision
    fix_timeout_s: float = 2.0
    max_sample_gap_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ('segment_length_m', 'max_segment_s', 'temperature_timeout_s',
                     'state_timeout_s', 'fix_timeout_s', 'max_sample_gap_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigurationError(f'{name} must be positive and finite, not {value}')


@dataclass(frozen=True)
class RelayReading:
    """The relay's real output: on = reads back ON; known = not OUTPUT_UNKNOWN."""

    on: bool
    known: bool = True


@dataclass(frozen=True)
class RateSetting:
    """What an ON command set: material and lb per lane-mile."""

    material: str
    rate_lb_per_lane_mile: float


@dataclass(frozen=True)
class SegmentRecord:
    """One road segment of the treatment record (SI, °C; times in s since the epoch)."""

    start_time: float
    end_time: float
    start_distance_m: float       # odometer of the shift at the start
    length_m: float
    mu_mean: float                # over valid samples; NaN if none
    mu_min: float
    mu_valid_share: float         # share of the samples with a valid estimate
    decision: Decision
    pavement_temp_c: float        # mean of the fresh readings; NaN if none
    air_temp_c: float
    applicator_on: bool           # the relay read back ON during this segment
    time_on_s: float
    treated_m: float
    material: str                 # '' while off
    rate_lb_per_lane_mile: float  # 0 while off
    material_lb: float
    flags: Flag
    path: tuple[LatLon, ...] = ()  # (lat, lon) from start to end; () without a fix

    @property
    def duration_s(self) -> float:
        return self.end_time - self.start_time

    @property
    def speed_mps(self) -> float:
        return self.length_m / self.duration_s if self.duration_s > 0.0 else 0.0


@dataclass
class _Open:
    """The segment being driven."""

    state: tuple[bool, Decision, str, float]
    start_time: float
    start_distance_m: float
    end_time: float = 0.0
    length_m: float = 0.0
    samples: int = 0
    mu_count: int = 0
    mu_sum: float = 0.0
    mu_min: float = math.inf
    pavement: list[float] = field(default_factory=lambda: [0.0, 0.0])  # sum, count
    air: list[float] = field(default_factory=lambda: [0.0, 0.0])
    time_on_s: float = 0.0
    treated_m: float = 0.0
    flags: Flag = field(default_factory=lambda: Flag(0))


class Segmenter:
    """Feed it the stamped inputs and the friction samples; it returns finished segments.

    `start_distance_m` continues the odometer of a shift being appended to.
    """

    def __init__(self, config: SegmenterConfig, start_distance_m: float = 0.0) -> None:
        self.config = config
        self.relay: StepHistory[RelayReading] = StepHistory()
        self.decision: StepHistory[Decision] = StepHistory()
        self.rate: StepHistory[RateSetting] = StepHistory()   # ON commands only
        self.pavement: StepHistory[float] = StepHistory()
        self.air: StepHistory[float] = StepHistory()
        self.fixes = FixTrack(config.fix_timeout_s)
        self._odometer = start_distance_m
        self._last_t: float | None = None
        self._last_v = 0.0
        self._open: _Open | None = None
        self._last_end: tuple[float, LatLon] | None = None
        self.rejected_samples = 0

    @property
    def odometer_m(self) -> float:
        """Road driven in the shift so far, m (finished and open segment)."""
        return self._odometer

    def add_command(self, t: float, apply: bool, material: str, rate: float) -> None:
        """An ApplicationCommand; only an ON command sets what the relay spreads."""
        if apply:
            self.rate.add(t, RateSetting(material, rate))

    def add_samples(self, t0: float, sample_rate: float, mu: Sequence[float],
                    valid: Sequence[bool], speed: Sequence[float]) -> list[SegmentRecord]:
        """A batch of friction samples from t0 at `sample_rate`; returns the segments it
        finished. A non-finite or negative speed, or a time not after the last, is
        skipped (counted in `rejected_samples`)."""
        done: list[SegmentRecord] = []
        period, t0 = 1.0 / sample_rate, float(t0)
        for i, v in enumerate(speed):
            t = t0 + i * period
            if not (math.isfinite(v) and v >= 0.0 and math.isfinite(t)) or \
                    (self._last_t is not None and t <= self._last_t):
                self.rejected_samples += 1
                continue
            self._step(t, float(mu[i]), bool(valid[i]), float(v), done)
        if self._last_t is not None:
            self._prune(self._last_t)
        return done

    def flush(self) -> SegmentRecord | None:
        """Finish the open segment (on shutdown); None if nothing was driven in it."""
        seg, self._open = self._open, None
        if seg is None or seg.samples == 0:
            return None
        return self._close(seg)

    # --- per sample -------------------------------------------------------------------
    def _step(self, t: float, mu: float, valid: bool, v: float,
              done: list[SegmentRecord]) -> None:
        state, flags = self._state(t)
        last_t, self._last_t = self._last_t, t
        last_v, self._last_v = self._last_v, v
        if last_t is None:
            self._open = _Open(state, t, self._odometer, end_time=t)
            return
        seg = self._open
        if state != seg.state:
            if seg.samples:
                done.append(self._close(seg))
            seg = self._open = _Open(state, last_t, self._odometer, end_time=last_t)
        dt = t - last_t
        if dt > self.config.max_sample_gap_s:
            flags |= Flag.SAMPLE_GAP
        ds = 0.5 * (last_v + v) * dt
        seg.end_time = t
        seg.length_m += ds
        self._odometer += ds
        seg.samples += 1
        if valid and math.isfinite(mu):
            seg.mu_count += 1
            seg.mu_sum += mu
            seg.mu_min = min(seg.mu_min, mu)
        else:
            flags |= Flag.ESTIMATE_INVALID
        timeout = self.config.temperature_timeout_s
        for history, acc in ((self.pavement, seg.pavement), (self.air, seg.air)):
            held = history.at(t)
            if held is None or held.age_s > timeout or not math.isfinite(held.value):
                flags |= Flag.TEMPERATURE_STALE
            else:
                acc[0] += held.value
                acc[1] += 1
        if state[0]:
            seg.time_on_s += dt
            seg.treated_m += ds
        seg.flags |= flags
        if seg.length_m >= self.config.segment_length_m or \
                t - seg.start_time >= self.config.max_segment_s:
            done.append(self._close(seg))
            self._open = _Open(state, t, self._odometer, end_time=t)

    def _state(self, t: float) -> tuple[tuple[bool, Decision, str, float], Flag]:
        """(relay on, decision, material, rate) at t, and the flags of their quality."""
        flags = Flag(0)
        timeout = self.config.state_timeout_s
        relay = self.relay.at(t)
        on = False
        if relay is None or relay.age_s > timeout or not relay.value.known:
            flags |= Flag.RELAY_UNKNOWN
        else:
            on = relay.value.on
        held = self.decision.at(t)
        decision = held.value if held is not None and held.age_s <= timeout \
            else Decision.UNKNOWN
        material, rate = '', 0.0
        if on:
            setting = self.rate.at(t)
            if setting is None:
                flags |= Flag.RATE_UNKNOWN
            else:
                material, rate = setting.value.material, setting.value.rate_lb_per_lane_mile
        return (on, decision, material, rate), flags

    def _prune(self, t: float) -> None:
        horizon = t - max(self.config.max_segment_s, self.config.fix_timeout_s) - 1.0
        for history in (self.relay, self.decision, self.rate, self.pavement, self.air):
            history.prune(horizon)
        self.fixes.prune(horizon)

    # --- closing ----------------------------------------------------------------------
    def _close(self, seg: _Open) -> SegmentRecord:
        on, decision, material, rate = seg.state
        flags = seg.flags
        path = self._path(seg.start_time, seg.end_time)
        if not path:
            flags |= Flag.NO_FIX
        lb = rate * seg.treated_m / METRES_PER_MILE
        return SegmentRecord(
            start_time=seg.start_time, end_time=seg.end_time,
            start_distance_m=seg.start_distance_m, length_m=seg.length_m,
            mu_mean=seg.mu_sum / seg.mu_count if seg.mu_count else math.nan,
            mu_min=seg.mu_min if seg.mu_count else math.nan,
            mu_valid_share=seg.mu_count / seg.samples,
            decision=decision,
            pavement_temp_c=seg.pavement[0] / seg.pavement[1] if seg.pavement[1] else math.nan,
            air_temp_c=seg.air[0] / seg.air[1] if seg.air[1] else math.nan,
            applicator_on=on, time_on_s=seg.time_on_s, treated_m=seg.treated_m,
            material=material, rate_lb_per_lane_mile=rate, material_lb=lb, flags=flags,
            path=path)

    def _path(self, start: float, end: float) -> tuple[LatLon, ...]:
        """Start, the fixes in between and the end; () unless both ends are known. A
        segment starting where the last one ended starts at its end point."""
        first = self._last_end[1] if self._last_end and self._last_end[0] == start \
            else self.fixes.position(start)
        last = self.fixes.position(end)
        if first is None or last is None:
            self._last_end = None
            return ()
        self._last_end = (end, last)
        return (first, *self.fixes.fixes_between(start, end), last)


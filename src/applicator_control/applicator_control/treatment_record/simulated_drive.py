"""A made-up drive with known truth, for the tests, the benchmark and the demo.

`SimulatedRoute` places the truck on a polyline by distance driven; it stands in for the
vehicle's GNSS receiver until a GNSS simulator provides `gnss/fix`. `TreatmentDrive` is a
whole drive in time: a piecewise-linear speed profile, friction, decisions, temperatures,
the relay's ON stretches with their commands, and the exact distance and pounds.
Nothing else of the record depends on this module.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import pairwise
import math

import numpy as np

from applicator_control.treatment_record.fix_track import LatLon, haversine_m
from applicator_control.treatment_record.segmenter import (
    Decision,
    RelayReading,
    Segmenter,
    SegmenterConfig,
    SegmentRecord,
)
from snowplow_runtime.units import METRES_PER_MILE

DEFAULT_WAYPOINTS: tuple[LatLon, ...] = (
    (44.97400, -93.23400), (44.97400, -93.23150), (44.97530, -93.22970),
    (44.97710, -93.22900), (44.97800, -93.22640), (44.97700, -93.22380),
    (44.97750, -93.22050), (44.97980, -93.21800), (44.98300, -93.21750),
)
"""A few kilometres of made-up winding road east of Minneapolis (turns of 45° at most)."""


class SimulatedRoute:
    """Points along straight legs between waypoints; past the end the last leg goes on."""

    def __init__(self, waypoints: tuple[LatLon, ...] = DEFAULT_WAYPOINTS) -> None:
        if len(waypoints) < 2:
            raise ValueError('a route needs at least two waypoints')
        self._points = waypoints
        self._lengths = [haversine_m(a, b) for a, b in pairwise(waypoints)]
        self._starts = [0.0, *np.cumsum(self._lengths[:-1]).tolist()]
        self.length_m = sum(self._lengths)

    def position(self, distance_m: float) -> LatLon:
        """The point `distance_m` along the route."""
        leg = max(0, min(len(self._lengths) - 1, bisect_right(self._starts, distance_m) - 1))
        share = (distance_m - self._starts[leg]) / self._lengths[leg]
        (lat0, lon0), (lat1, lon1) = self._points[leg], self._points[leg + 1]
        return (lat0 + share * (lat1 - lat0), lon0 + share * (lon1 - lon0))


@dataclass(frozen=True)
class Spreading:
    """A stretch of time the relay is ON, with what its commands set."""

    start_s: float          # s after the start of the drive
    end_s: float
    material: str
    rate_lb_per_lane_mile: float


@dataclass(frozen=True)
class Event:
    """One input of the logger, in the order it arrives: `kind` and its fields."""

    arrival: float          # s since the epoch
    kind: str               # samples | relay | command | decision | pavement | air | fix
    stamp: float
    values: dict


SPEED_PROFILE = ((0.0, 0.0), (10.0, 15.0), (60.0, 18.0), (70.0, 6.0), (80.0, 0.0),
                 (85.0, 0.0), (95.0, 13.0), (120.0, 13.0))
"""(s, m/s) breakpoints of one lap; the profile repeats."""
SPREADING = (Spreading(20.0, 35.0, 'salt_brine_prewet', 250.0),
             Spreading(40.0, 52.5, 'winter_sand', 600.0),
             Spreading(68.0, 90.0, 'salt_brine_prewet', 250.0))
"""ON stretches of one lap (the last one over a stop: no material at standstill)."""


class TreatmentDrive:
    """`laps` repetitions of one 120 s lap starting at `t0` (s since the epoch)."""

    LAP_S = SPEED_PROFILE[-1][0]

    def __init__(self, t0: float, laps: int = 1, *, sample_rate: float = 400.0,
                 batch: int = 10, fix_rate: float = 5.0, route: SimulatedRoute | None = None,
                 with_fix: bool = True) -> None:
        self.t0, self.laps, self.sample_rate, self.batch = t0, laps, sample_rate, batch
        self.fix_rate, self.with_fix = fix_rate, with_fix
        self.route = route or SimulatedRoute()
        times, speeds = zip(*SPEED_PROFILE, strict=True)
        self._times, self._speeds = np.array(times), np.array(speeds)
        self._lap_cumulative = np.concatenate(
            [[0.0], np.cumsum(np.diff(self._times) * (self._speeds[1:] + self._speeds[:-1]) / 2)])
        self.spreading = [Spreading(s.start_s + lap * self.LAP_S, s.end_s + lap * self.LAP_S,
                                    s.material, s.rate_lb_per_lane_mile)
                          for lap in range(laps) for s in SPREADING]
        self.duration_s = laps * self.LAP_S

    # --- truth ------------------------------------------------------------------------
    def speed(self, t: np.ndarray | float) -> np.ndarray:
        """m/s at t s after the start."""
        return np.interp(np.mod(t, self.LAP_S), self._times, self._speeds)

    def distance(self, t: float) -> float:
        """Exact road distance at t s after the start (integral of the profile), m."""
        lap, rest = divmod(t, self.LAP_S)
        i = max(0, int(np.searchsorted(self._times, rest, side='right')) - 1)
        i = min(i, len(self._times) - 2)
        v0, v = self._speeds[i], float(self.speed(rest))
        return lap * self._lap_cumulative[-1] + self._lap_cumulative[i] + \
            (rest - self._times[i]) * (v0 + v) / 2

    def true_pounds(self) -> dict[str, float]:
        """lb by material: rate × road driven while ON / mile."""
        pounds: dict[str, float] = {}
        for s in self.spreading:
            road = self.distance(min(s.end_s, self.duration_s)) - self.distance(s.start_s)
            pounds[s.material] = pounds.get(s.material, 0.0) + \
                s.rate_lb_per_lane_mile * road / METRES_PER_MILE
        return pounds

    def true_treated_m(self) -> float:
        return sum(self.distance(min(s.end_s, self.duration_s)) - self.distance(s.start_s)
                   for s in self.spreading)

    def mu(self, t: np.ndarray) -> np.ndarray:
        """Friction at t s: icy (0.25) while ON and a little before, dry (0.8) else."""
        low = np.zeros_like(t, dtype=bool)
        for s in self.spreading:
            low |= (t >= s.start_s - 0.5) & (t < s.end_s - 0.5)
        return np.where(low, 0.25, 0.8) + 0.02 * np.sin(7.0 * t)

    def spreading_at(self, t: float) -> Spreading | None:
        return next((s for s in self.spreading if s.start_s <= t < s.end_s), None)

    # --- the inputs, in arrival order ---------------------------------------------------
    def events(self) -> Iterator[Event]:
        """Every input of the drive, sorted by arrival (samples 30 ms after their last
        sample, fixes 50 ms after their stamp, the rest at once)."""
        events = [*self._samples(), *self._periodic()]
        events.sort(key=lambda e: e.arrival)
        return iter(events)

    def _samples(self) -> Iterator[Event]:
        n = round(self.duration_s * self.sample_rate)
        t = np.arange(n) / self.sample_rate
        speed, mu = self.speed(t), self.mu(t)
        valid = speed > 2.0
        for first in range(0, n, self.batch):
            part = slice(first, min(n, first + self.batch))
            stamp = self.t0 + t[part][0]
            yield Event(self.t0 + t[part][-1] + 0.03, 'samples', stamp, {
                'first_sequence': first, 'sample_rate': self.sample_rate,
                'mu': mu[part].tolist(), 'valid': valid[part].tolist(),
                'speed': speed[part].tolist()})

    def _periodic(self) -> Iterator[Event]:
        edges = sorted({x for s in self.spreading for x in (s.start_s, s.end_s)})
        relay_times = sorted({*np.arange(0.0, self.duration_s, 0.1).round(6).tolist(), *edges})
        for rel in relay_times:
            if rel < self.duration_s:
                on = self.spreading_at(rel) is not None
                yield Event(self.t0 + rel, 'relay', self.t0 + rel, {'on': on, 'known': True})
        for rel in np.arange(0.0, self.duration_s, 0.2):
            spreading = self.spreading_at(rel - 0.05) or self.spreading_at(rel)
            values = {'apply': spreading is not None,
                      'material': spreading.material if spreading else 'salt_brine_prewet',
                      'rate': spreading.rate_lb_per_lane_mile if spreading else 0.0}
            yield Event(self.t0 + rel, 'command', self.t0 + rel, values)
        for s in self.spreading:  # the ON command that switched the relay, just before it
            yield Event(self.t0 + s.start_s - 0.05, 'command', self.t0 + s.start_s - 0.05,
                        {'apply': True, 'material': s.material,
                         'rate': s.rate_lb_per_lane_mile})
        for rel in np.arange(0.0, self.duration_s, 0.1):
            low = float(self.mu(np.array([rel]))[0]) < 0.6
            decision = Decision.UNKNOWN if rel < 1.0 else (Decision.LOW if low else Decision.HIGH)
            yield Event(self.t0 + rel + 0.08, 'decision', self.t0 + rel, {'decision': decision})
        for rel in np.arange(0.0, self.duration_s, 1.0):
            pavement = -12.0 + 4.0 * math.sin(rel / 200.0)
            yield Event(self.t0 + rel, 'pavement', self.t0 + rel, {'celsius': pavement})
            yield Event(self.t0 + rel, 'air', self.t0 + rel, {'celsius': pavement - 3.0})
        if self.with_fix:
            for rel in np.arange(0.0, self.duration_s, 1.0 / self.fix_rate):
                lat, lon = self.route.position(self.distance(rel))
                yield Event(self.t0 + rel + 0.05, 'fix', self.t0 + rel,
                            {'latitude': lat, 'longitude': lon})


def feed(segmenter: Segmenter, event: Event) -> list[SegmentRecord]:
    """Hand one input of a simulated drive to a segmenter, as the node does; returns the
    segments it finished."""
    v, t = event.values, event.stamp
    if event.kind == 'samples':
        return segmenter.add_samples(t, v['sample_rate'], v['mu'], v['valid'], v['speed'])
    if event.kind == 'relay':
        segmenter.relay.add(t, RelayReading(v['on'], v['known']))
    elif event.kind == 'command':
        segmenter.add_command(t, v['apply'], v['material'], v['rate'])
    elif event.kind == 'decision':
        segmenter.decision.add(t, v['decision'])
    elif event.kind in ('pavement', 'air'):
        getattr(segmenter, event.kind).add(t, v['celsius'])
    elif event.kind == 'fix':
        segmenter.fixes.add(t, v['latitude'], v['longitude'])
    return []


def record_drive(drive: TreatmentDrive, config: SegmenterConfig | None = None
                 ) -> list[SegmentRecord]:
    """Every segment of a whole drive, the open one included."""
    segmenter = Segmenter(config or SegmenterConfig())
    records = [r for event in drive.events() for r in feed(segmenter, event)]
    last = segmenter.flush()
    return records + ([last] if last else [])

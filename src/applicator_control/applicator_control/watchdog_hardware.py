"""The applicator's real state from its output pins, with the external watchdog (§3.1).

relay_node drives two outputs: the relay pin, active low as wired in report §3.1, and a
heartbeat that it toggles every state period while it is healthy. A retriggerable
monostable, triggered by every heartbeat edge, holds the solid-state relay's enable for
``timeout_s`` after the newest edge. The spreader runs only while the relay pin is at its
ON level and the enable is held, so when the process dies or stops, the spreader stops at
most ``timeout_s`` after the last edge, whatever level the relay pin was left at.

The pin log is what the sim backend writes: one line ``time,relay,heartbeat`` (s on
CLOCK_MONOTONIC, levels 0/1) per write of either pin.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise

from applicator_control.errors import InvalidInputError


@dataclass(frozen=True)
class PinSample:
    """Both output levels (True = high) from ``t`` (s) until the next sample."""

    t: float
    relay: bool
    heartbeat: bool


def format_pin_sample(sample: PinSample) -> str:
    """One line of the pin log."""
    return f'{sample.t:.6f},{int(sample.relay)},{int(sample.heartbeat)}\n'


def parse_pin_log(text: str) -> list[PinSample]:
    """The samples of a pin log; a malformed line raises InvalidInputError with its number."""
    samples = []
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            t, relay, heartbeat = line.split(',')
            if relay not in ('0', '1') or heartbeat not in ('0', '1'):
                raise ValueError('levels must be 0 or 1')
            samples.append(PinSample(float(t), relay == '1', heartbeat == '1'))
        except ValueError as error:
            raise InvalidInputError(f'pin log line {number} {line!r}: {error}') from None
    return samples


def heartbeat_edges(samples: Sequence[PinSample]) -> list[float]:
    """Times at which the heartbeat changed level."""
    return [b.t for a, b in pairwise(samples) if a.heartbeat != b.heartbeat]


def spreading_intervals(
    samples: Iterable[PinSample],
    timeout_s: float | None,
    end: float,
    active_low: bool = True,
) -> list[tuple[float, float]]:
    """Intervals ``[start, stop)`` up to ``end`` in which the spreader runs.

    ``timeout_s`` is the monostable's; None models the output without an external
    watchdog (the SSR always enabled). The monostable is released at power-up, so the
    enable needs a first edge.
    """
    ordered = sorted(samples, key=lambda sample: sample.t)
    if ordered and end < ordered[-1].t:
        raise InvalidInputError(f'end {end} is before the last pin sample {ordered[-1].t}')
    on_level = not active_low
    intervals: list[tuple[float, float]] = []
    last_edge = None
    for index, sample in enumerate(ordered):
        if index and sample.heartbeat != ordered[index - 1].heartbeat:
            last_edge = sample.t
        stop = ordered[index + 1].t if index + 1 < len(ordered) else end
        if sample.relay != on_level:
            continue
        if timeout_s is not None:
            if last_edge is None:
                continue
            stop = min(stop, last_edge + timeout_s)
        if stop > sample.t:
            _append(intervals, sample.t, stop)
    return intervals


def _append(intervals: list[tuple[float, float]], start: float, stop: float) -> None:
    if intervals and intervals[-1][1] >= start:
        intervals[-1] = (intervals[-1][0], max(intervals[-1][1], stop))
    else:
        intervals.append((start, stop))

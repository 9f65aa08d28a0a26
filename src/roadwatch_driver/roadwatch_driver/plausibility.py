"""Plausibility of RoadWatch readings: a bounded rate of change, agreement at the line.

The frame's XOR checksum passes the same bit flipped in two characters, so a frame can
decode to temperatures never sent. A reading is accepted when both temperatures lie within
``tolerance_c + max_rate_c_per_s * Δt`` of the last accepted reading and the pavement stays
on the same side of the spot-treatment line (report §3.2: 15 °F). Any other reading waits
until ``confirm_frames`` consecutive readings agree (each within that bound of the one
before, all on one side of the line); so does the first reading, and the first after a gap
of more than ``max_gap_s``. A single bad frame never reaches the control law.
"""

from dataclasses import dataclass
import math

from .errors import ConfigError
from .frame import Reading

START, RATE, CROSSING = 'unconfirmed_start', 'implausible_rate', 'unconfirmed_crossing'
"""Why a reading waited; counted as its rejection reason if its run is never confirmed."""


@dataclass(frozen=True)
class PlausibilityConfig:
    """Bounds in °C and seconds; ``line_c`` is the pavement spot-treatment line."""

    max_rate_c_per_s: float
    tolerance_c: float
    confirm_frames: int
    line_c: float
    max_gap_s: float

    def __post_init__(self) -> None:
        for name in ('max_rate_c_per_s', 'max_gap_s'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f'{name} must be a finite number > 0, got {value!r}')
        if not (math.isfinite(self.tolerance_c) and self.tolerance_c >= 0.0):
            raise ConfigError(f'tolerance_c must be a finite number >= 0, '
                              f'got {self.tolerance_c!r}')
        if not math.isfinite(self.line_c):
            raise ConfigError(f'line_c must be finite, got {self.line_c!r}')
        if isinstance(self.confirm_frames, bool) or not isinstance(self.confirm_frames, int) \
                or self.confirm_frames < 2:
            raise ConfigError(f'confirm_frames must be an integer >= 2, '
                              f'got {self.confirm_frames!r}')


@dataclass
class PlausibilityCounters:
    """Readings accepted, runs confirmed, and readings rejected by reason."""

    accepted: int = 0
    confirmations: int = 0
    unconfirmed_start: int = 0
    implausible_rate: int = 0
    unconfirmed_crossing: int = 0

    @property
    def rejected(self) -> int:
        return self.unconfirmed_start + self.implausible_rate + self.unconfirmed_crossing


class PlausibilityFilter:
    """Passes a reading only once it is plausible; see the module docstring."""

    def __init__(self, config: PlausibilityConfig) -> None:
        self.config = config
        self.counters = PlausibilityCounters()
        self._accepted: Reading | None = None
        self._run: list[tuple[Reading, str]] = []

    @property
    def accepted(self) -> Reading | None:
        """The last accepted reading."""
        return self._accepted

    @property
    def pending(self) -> int:
        """Readings waiting for confirmation."""
        return len(self._run)

    def update(self, reading: Reading) -> Reading | None:
        """``reading`` if it is accepted now, else None (it waits or is rejected)."""
        last = self._accepted
        if last is not None and reading.receive_time_s - last.receive_time_s \
                > self.config.max_gap_s:
            last = self._accepted = None
        if last is not None and self._agrees(last, reading):
            self._abandon_run()
            return self._accept(reading)
        if self._run and not self._agrees(self._run[-1][0], reading):
            self._abandon_run()
        if last is None:
            reason = START
        elif self._side(last) == self._side(reading):
            reason = RATE
        else:
            reason = CROSSING
        self._run.append((reading, reason))
        if len(self._run) < self.config.confirm_frames:
            return None
        self._run.clear()
        self.counters.confirmations += 1
        return self._accept(reading)

    def _accept(self, reading: Reading) -> Reading:
        self._accepted = reading
        self.counters.accepted += 1
        return reading

    def _abandon_run(self) -> None:
        for _, reason in self._run:
            setattr(self.counters, reason, getattr(self.counters, reason) + 1)
        self._run.clear()

    def _side(self, reading: Reading) -> bool:
        return reading.pavement_temperature_c < self.config.line_c

    def _agrees(self, before: Reading, after: Reading) -> bool:
        """Same side of the line, and both temperatures within the bound of ``before``."""
        elapsed = after.receive_time_s - before.receive_time_s
        if not 0.0 <= elapsed <= self.config.max_gap_s or self._side(before) != self._side(after):
            return False
        bound = self.config.tolerance_c + self.config.max_rate_c_per_s * elapsed
        return (abs(after.air_temperature_c - before.air_temperature_c) <= bound
                and abs(after.pavement_temperature_c - before.pavement_temperature_c) <= bound)

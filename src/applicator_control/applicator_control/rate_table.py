"""MnDOT "Deicing Application Rate Guidelines" (report appendix, used by §3.2) as a lookup table.

The data file ``data/mndot_application_rates.csv`` has one line per printed table line. The four
material cells are copied verbatim (en dashes, footnote asterisks and notes included); the other
columns make the printed layout machine-readable:

* ``temp_low_f`` / ``temp_high_f``: band bounds in °F, empty = unbounded. Bands are half-open,
  ``low <= T < high``, so 15.0 °F belongs to "15 - 20" and 0.0 °F to "0 to 15".
* ``trend``: the handbook prints a pavement-temperature trend arrow (rising / falling) beside each
  temperature. The report's copy lost the arrows, which leaves two rows each for ">30°/30°",
  "25 - 30", "20 - 25" and "15 - 20". In every pair the first row is the rising row and the second
  the falling row: the falling row carries the rates of the next colder rising row (a falling
  temperature is treated as colder). ">30°" (rising) and "30°" (falling) together cover
  T >= 30 °F. "0 to 15" and "< 0" have one row for both trends (``any``). ``Trend.STEADY`` uses
  the rising rows; an unknown trend should be passed as ``Trend.FALLING`` (higher rates).
* ``condition``: ``snow``, ``freezing_rain`` or ``snow_or_freezing_rain`` (matches both). A cell
  note "for frz. rain" limits that cell to freezing rain.
* The printed "~" glyph is a lost degree sign ("(~F)", "-10~") and is written "°".

Rates are lb per two-lane mile (24 ft of pavement); a single lane takes half. The table heading
says its rates are the middle of a range, so the default of a printed range is its midpoint.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import csv
from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache
from importlib import resources
import math
from pathlib import Path
import re
from typing import TypeVar

from applicator_control.errors import (
    ConfigurationError,
    InvalidInputError,
    NoGuidelineError,
    NotRecommendedError,
    UnknownNameError,
)
from applicator_control.units import lb_per_mile_to_kg_per_km
from snowplow_runtime.units import celsius_to_fahrenheit, fahrenheit_to_celsius


class Material(StrEnum):
    """Material columns of the table (values match friction_msgs/ApplicationCommand)."""

    SALT_BRINE_PREWET = 'salt_brine_prewet'
    SALT_BLEND_PREWET = 'salt_blend_prewet'
    DRY_SALT = 'dry_salt'
    WINTER_SAND = 'winter_sand'


class Condition(StrEnum):
    """Weather condition of a table row."""

    SNOW = 'snow'
    FREEZING_RAIN = 'freezing_rain'


class Trend(StrEnum):
    """Pavement temperature trend."""

    RISING = 'rising'
    STEADY = 'steady'
    FALLING = 'falling'


FOOTNOTES: Mapping[str, str] = {
    '*': 'Dry salt is not recommended. It is likely to blow off the road before it melts ice.',
    '**': 'A blend of 6 – 8 gal/ton MgCl2 or CaCl2 added to NaCl can melt ice as low as -10°.',
}
"""Footnotes printed under the table, keyed by their marker."""

NOT_RECOMMENDED = 'Not recommended'

_ROW_TRENDS: Mapping[str, frozenset[Trend]] = {
    'rising': frozenset({Trend.RISING, Trend.STEADY}),
    'falling': frozenset({Trend.FALLING}),
    'any': frozenset(Trend),
}
_ROW_CONDITIONS: Mapping[str, frozenset[Condition]] = {
    'snow': frozenset({Condition.SNOW}),
    'freezing_rain': frozenset({Condition.FREEZING_RAIN}),
    'snow_or_freezing_rain': frozenset(Condition),
}
_NOTE_CONDITIONS: Mapping[str, Condition] = {'for frz. rain': Condition.FREEZING_RAIN}
_CELL_PATTERN = re.compile(r'^(\d+)(?:\s*[–-]\s*(\d+))?(\*{0,2})(?:\s+(\S.*))?$')

_E = TypeVar('_E', Material, Condition, Trend)


def coerce_name(enum_type: type[_E], value: _E | str) -> _E:
    """Return ``value`` as a member of ``enum_type``; a clear error lists the valid names."""
    try:
        return enum_type(value)
    except ValueError:
        valid = ', '.join(member.value for member in enum_type)
        raise UnknownNameError(
            f'unknown {enum_type.__name__.lower()} {value!r}; valid names: {valid}'
        ) from None


@dataclass(frozen=True)
class RateEntry:
    """One material cell of the table for a looked-up temperature and condition."""

    material: Material
    condition: Condition
    row: int
    temp_label: str
    action: str
    cell: str
    min_lb_per_two_lane_mile: float
    max_lb_per_two_lane_mile: float
    note: str
    footnote: str

    @property
    def default_lb_per_two_lane_mile(self) -> float:
        """Middle of the printed range (the printed value when there is no range)."""
        return 0.5 * (self.min_lb_per_two_lane_mile + self.max_lb_per_two_lane_mile)

    @property
    def default_lb_per_lane_mile(self) -> float:
        return 0.5 * self.default_lb_per_two_lane_mile

    @property
    def min_lb_per_lane_mile(self) -> float:
        return 0.5 * self.min_lb_per_two_lane_mile

    @property
    def max_lb_per_lane_mile(self) -> float:
        return 0.5 * self.max_lb_per_two_lane_mile

    @property
    def default_kg_per_lane_km(self) -> float:
        return lb_per_mile_to_kg_per_km(self.default_lb_per_lane_mile)


@dataclass(frozen=True)
class RateCell:
    """A parsed material cell; ``minimum`` is None for "Not recommended"."""

    text: str
    minimum: float | None
    maximum: float | None
    footnote: str
    note: str

    @classmethod
    def parse(cls, text: str) -> RateCell:
        if text == NOT_RECOMMENDED:
            return cls(text, None, None, '', '')
        match = _CELL_PATTERN.match(text)
        if match is None:
            raise ConfigurationError(f'cannot parse rate table cell {text!r}')
        low, high, marker, note = match.groups()
        maximum = float(high) if high is not None else float(low)
        if maximum < float(low):
            raise ConfigurationError(f'rate range {text!r} is decreasing')
        return cls(text, float(low), maximum, FOOTNOTES[marker] if marker else '', note or '')


@dataclass(frozen=True)
class GuidelineRow:
    """One printed line of the table."""

    row: int
    temp_label: str
    temp_low_f: float
    temp_high_f: float
    trend: str
    condition_label: str
    condition: str
    action: str
    cells: Mapping[Material, RateCell]

    def covers(self, temp_f: float, trend: Trend, condition: Condition) -> bool:
        return (
            self.temp_low_f <= temp_f < self.temp_high_f
            and trend in _ROW_TRENDS[self.trend]
            and condition in _ROW_CONDITIONS[self.condition]
        )

    def overlaps(self, other: GuidelineRow) -> bool:
        """True when both rows would answer the same (temperature, trend, condition) query."""
        return (
            self.temp_low_f < other.temp_high_f
            and other.temp_low_f < self.temp_high_f
            and bool(_ROW_TRENDS[self.trend] & _ROW_TRENDS[other.trend])
            and bool(_ROW_CONDITIONS[self.condition] & _ROW_CONDITIONS[other.condition])
        )


def _bound(text: str, unbounded: float) -> float:
    return float(text) if text.strip() else unbounded


def _row_from_record(record: Mapping[str, str]) -> GuidelineRow:
    if record['trend'] not in _ROW_TRENDS or record['condition'] not in _ROW_CONDITIONS:
        raise ConfigurationError(f'bad trend/condition in rate table row {record["row"]}')
    return GuidelineRow(
        row=int(record['row']),
        temp_label=record['temp_label'],
        temp_low_f=_bound(record['temp_low_f'], -math.inf),
        temp_high_f=_bound(record['temp_high_f'], math.inf),
        trend=record['trend'],
        condition_label=record['condition_label'],
        condition=record['condition'],
        action=record['action'],
        cells={material: RateCell.parse(record[material.value]) for material in Material},
    )


class RateTable:
    """The guideline rows with a validated, unambiguous lookup."""

    def __init__(self, rows: Sequence[GuidelineRow]) -> None:
        for i, first in enumerate(rows):
            for second in rows[i + 1 :]:
                if first.overlaps(second):
                    raise ConfigurationError(
                        f'rate table rows {first.row} and {second.row} overlap'
                    )
        self._rows = tuple(rows)

    @classmethod
    def from_csv(cls, path: Path) -> RateTable:
        with open(path, newline='', encoding='utf-8') as stream:
            return cls([_row_from_record(record) for record in csv.DictReader(stream)])

    @property
    def rows(self) -> tuple[GuidelineRow, ...]:
        return self._rows

    def lookup(
        self,
        pavement_temp_c: float,
        condition: Condition | str,
        material: Material | str,
        trend: Trend | str = Trend.FALLING,
    ) -> RateEntry:
        """Rate for a pavement temperature in °C; raises a RateUnavailableError subclass."""
        if math.isnan(pavement_temp_c):
            raise InvalidInputError('pavement temperature is NaN')
        condition = coerce_name(Condition, condition)
        material = coerce_name(Material, material)
        trend = coerce_name(Trend, trend)
        temp_f = celsius_to_fahrenheit(pavement_temp_c)
        row = self._row_for(temp_f, trend, condition)
        cell = row.cells[material]
        where = f'{row.temp_label} {row.condition_label} (MnDOT table row {row.row})'
        if cell.minimum is None or cell.maximum is None:
            raise NotRecommendedError(f'{material.value} is not recommended at {where}')
        note_condition = _NOTE_CONDITIONS.get(cell.note)
        if note_condition is not None and note_condition is not condition:
            raise NoGuidelineError(
                f'{material.value} rate {cell.text!r} at {where} is given only for '
                f'{note_condition.value}, not {condition.value}'
            )
        return RateEntry(
            material=material,
            condition=condition,
            row=row.row,
            temp_label=row.temp_label,
            action=row.action,
            cell=cell.text,
            min_lb_per_two_lane_mile=cell.minimum,
            max_lb_per_two_lane_mile=cell.maximum,
            note=cell.note,
            footnote=cell.footnote,
        )

    def require_rates_below(
        self, temp_c: float, condition: Condition | str, material: Material | str
    ) -> None:
        """Raise unless every band below ``temp_c`` gives a rate for any trend."""
        limit_f = celsius_to_fahrenheit(temp_c)
        for row in self._rows:
            if row.temp_low_f < limit_f:
                probe_c = fahrenheit_to_celsius(_inside(row.temp_low_f, row.temp_high_f))
                for trend in _ROW_TRENDS[row.trend]:
                    self.lookup(probe_c, condition, material, trend)

    def _row_for(self, temp_f: float, trend: Trend, condition: Condition) -> GuidelineRow:
        for row in self._rows:
            if row.covers(temp_f, trend, condition):
                return row
        raise NoGuidelineError(
            f'no MnDOT guideline row for {condition.value} at {temp_f:.1f} °F '
            f'with a {trend.value} trend'
        )


def _inside(low: float, high: float) -> float:
    """A temperature well inside the band [low, high) (1 °F from a single finite bound)."""
    if math.isfinite(low) and math.isfinite(high):
        return 0.5 * (low + high)
    return low + 1.0 if math.isfinite(low) else high - 1.0


@lru_cache(maxsize=1)
def default_table() -> RateTable:
    """The table shipped in ``applicator_control/data`` (parsed once)."""
    source = resources.files('applicator_control') / 'data' / 'mndot_application_rates.csv'
    with resources.as_file(source) as path:
        return RateTable.from_csv(path)


def lookup_rate(
    pavement_temp_c: float,
    condition: Condition | str,
    material: Material | str,
    trend: Trend | str = Trend.FALLING,
) -> RateEntry:
    """Rate from the shipped MnDOT table; see :meth:`RateTable.lookup`."""
    return default_table().lookup(pavement_temp_c, condition, material, trend)

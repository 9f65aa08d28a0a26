"""MnDOT rate table (report appendix) lookups checked against the printed cells."""

import csv
from dataclasses import replace
import math
from pathlib import Path

import pytest

from applicator_control.errors import (
    ConfigurationError,
    InvalidInputError,
    NoGuidelineError,
    NotRecommendedError,
    UnknownNameError,
)
from applicator_control.rate_table import (
    FOOTNOTES,
    Material,
    RateTable,
    Trend,
    default_table,
    lookup_rate,
)
from snowplow_runtime.units import fahrenheit_to_celsius

REPORT = (Path(__file__).resolve().parents[3].parent / 'shared' / 'reference'
          / 'winter-road-maintenance-report.md')
"""The report's text, in ../shared beside the workspace."""
DATA = Path(__file__).resolve().parents[1] / 'applicator_control' / 'data'

# (°F, trend, condition, material) -> (table row, min, max, note) as printed in the report.
PRINTED_CELLS = [
    ((35.0, 'rising', 'snow', 'salt_brine_prewet'), (1, 80, 80, '')),
    ((35.0, 'rising', 'freezing_rain', 'dry_salt'), (2, 100, 200, '')),
    ((31.0, 'falling', 'freezing_rain', 'salt_brine_prewet'), (4, 150, 200, '')),
    ((27.0, 'rising', 'snow', 'salt_blend_prewet'), (5, 100, 140, '')),
    ((27.0, 'falling', 'freezing_rain', 'winter_sand'), (8, 400, 400, '')),
    ((22.0, 'rising', 'snow', 'salt_brine_prewet'), (9, 160, 240, '')),
    ((22.0, 'rising', 'freezing_rain', 'winter_sand'), (9, 400, 400, '')),
    ((22.0, 'falling', 'snow', 'salt_blend_prewet'), (10, 175, 250, '')),
    ((22.0, 'falling', 'freezing_rain', 'dry_salt'), (11, 300, 400, '')),
    ((17.0, 'rising', 'freezing_rain', 'dry_salt'), (13, 300, 400, '')),
    ((17.0, 'falling', 'freezing_rain', 'winter_sand'), (14, 500, 500, 'for frz. rain')),
    ((10.0, 'rising', 'snow', 'winter_sand'), (15, 500, 750, 'spot treat as needed')),
    ((10.0, 'falling', 'snow', 'salt_blend_prewet'), (15, 300, 400, '')),
    ((-5.0, 'steady', 'snow', 'salt_blend_prewet'), (16, 400, 600, '')),
    ((-5.0, 'falling', 'snow', 'winter_sand'), (16, 500, 750, 'spot treat as needed')),
]


@pytest.mark.parametrize(('query', 'printed'), PRINTED_CELLS)
def test_cells_match_the_printed_table(query, printed):
    temp_f, trend, condition, material = query
    row, low, high, note = printed
    entry = lookup_rate(fahrenheit_to_celsius(temp_f), condition, material, trend)
    assert entry.row == row
    assert entry.min_lb_per_two_lane_mile == low
    assert entry.max_lb_per_two_lane_mile == high
    assert entry.default_lb_per_two_lane_mile == pytest.approx(0.5 * (low + high), abs=1e-12)
    assert entry.default_lb_per_lane_mile == pytest.approx(0.25 * (low + high), abs=1e-12)
    assert entry.note == note


def test_lane_mile_and_si_rates_of_the_sand_spot_treatment():
    entry = lookup_rate(fahrenheit_to_celsius(10.0), 'snow', Material.WINTER_SAND)
    assert entry.default_lb_per_two_lane_mile == 625.0
    assert (entry.min_lb_per_lane_mile, entry.max_lb_per_lane_mile) == (250.0, 375.0)
    # 312.5 lb/mile * 0.45359237 kg/lb / 1.609344 km/mile
    assert entry.default_kg_per_lane_km == pytest.approx(88.0779, abs=1e-4)


def test_footnotes_are_attached():
    dry = lookup_rate(fahrenheit_to_celsius(35.0), 'snow', 'dry_salt', 'rising')
    assert dry.cell == '100*'
    assert dry.footnote == FOOTNOTES['*']
    blend = lookup_rate(fahrenheit_to_celsius(-5.0), 'snow', 'salt_blend_prewet')
    assert blend.cell == '400 – 600**'
    assert 'MgCl2' in blend.footnote


@pytest.mark.parametrize(
    ('temp_f', 'trend', 'row'),
    [
        (-0.01, 'rising', 16),
        (0.0, 'rising', 15),
        (14.99, 'falling', 15),
        (15.0, 'rising', 12),
        (15.0, 'falling', 14),
        (19.99, 'rising', 12),
        (20.0, 'rising', 9),
        (24.99, 'falling', 10),
        (25.0, 'rising', 5),
        (29.99, 'falling', 7),
        (30.0, 'rising', 1),
        (30.0, 'falling', 3),
        (80.0, 'falling', 3),
        (22.0, 'steady', 9),
    ],
)
def test_band_edges_are_half_open(temp_f, trend, row):
    entry = lookup_rate(fahrenheit_to_celsius(temp_f), 'snow', 'salt_blend_prewet', trend)
    assert entry.row == row


def test_unknown_trend_defaults_to_the_falling_row():
    entry = lookup_rate(fahrenheit_to_celsius(22.0), 'snow', 'salt_brine_prewet')
    assert (entry.row, entry.min_lb_per_two_lane_mile) == (10, 200)


@pytest.mark.parametrize(
    ('temp_f', 'condition', 'material', 'trend'),
    [
        (10.0, 'snow', 'salt_brine_prewet', 'rising'),
        (-5.0, 'snow', 'dry_salt', 'falling'),
        (35.0, 'snow', 'winter_sand', 'rising'),
        (22.0, 'snow', 'winter_sand', 'falling'),
    ],
)
def test_not_recommended_cells_raise(temp_f, condition, material, trend):
    with pytest.raises(NotRecommendedError, match='not recommended'):
        lookup_rate(fahrenheit_to_celsius(temp_f), condition, material, trend)


def test_freezing_rain_only_cell_is_not_a_snow_rate():
    with pytest.raises(NoGuidelineError, match='only for freezing_rain'):
        lookup_rate(fahrenheit_to_celsius(17.0), 'snow', 'winter_sand', 'falling')


def test_no_freezing_rain_guideline_below_15f():
    with pytest.raises(NoGuidelineError, match='freezing_rain'):
        lookup_rate(fahrenheit_to_celsius(10.0), 'freezing_rain', 'winter_sand')


def test_unknown_names_and_nan_are_clear_errors():
    with pytest.raises(UnknownNameError, match='winter_sand'):
        lookup_rate(-12.0, 'snow', 'rock salt')
    with pytest.raises(UnknownNameError, match='freezing_rain'):
        lookup_rate(-12.0, 'hail', 'winter_sand')
    with pytest.raises(UnknownNameError, match='falling'):
        lookup_rate(-12.0, 'snow', 'winter_sand', 'up')
    with pytest.raises(InvalidInputError):
        lookup_rate(math.nan, 'snow', 'winter_sand')


def test_require_rates_below_spot_threshold():
    table = default_table()
    table.require_rates_below(fahrenheit_to_celsius(15.0), 'snow', 'winter_sand')
    table.require_rates_below(fahrenheit_to_celsius(15.0), 'snow', 'salt_blend_prewet')
    with pytest.raises(NotRecommendedError):
        table.require_rates_below(fahrenheit_to_celsius(15.0), 'snow', 'salt_brine_prewet')
    with pytest.raises(NotRecommendedError):  # 15 - 20 rising: sand not recommended for snow
        table.require_rates_below(fahrenheit_to_celsius(17.0), 'snow', 'winter_sand')


def test_table_rejects_overlapping_rows_and_bad_cells(tmp_path):
    rows = default_table().rows
    with pytest.raises(ConfigurationError, match='overlap'):
        RateTable([*rows, replace(rows[0], row=99)])
    source = (DATA / 'mndot_application_rates.csv').read_text(encoding='utf-8')
    bad = tmp_path / 'bad.csv'
    bad.write_text(source.replace('80 – 160', 'eighty', 1), encoding='utf-8')
    with pytest.raises(ConfigurationError, match='eighty'):
        RateTable.from_csv(bad)


def test_every_band_and_trend_has_a_snow_row():
    table = default_table()
    for temp_f in (-40.0, -0.5, 0.0, 7.0, 15.0, 18.0, 20.0, 23.0, 25.0, 28.0, 30.0, 60.0):
        for trend in Trend:
            entry = table.lookup(fahrenheit_to_celsius(temp_f), 'snow', 'salt_blend_prewet', trend)
            assert entry.min_lb_per_two_lane_mile > 0


@pytest.mark.skipif(not REPORT.exists(), reason='report text not available')
def test_data_file_matches_the_report_table_line_by_line():
    lines = REPORT.read_text(encoding='utf-8').splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith('Pavement Temp.')) + 2
    printed = [line.split('\t') for line in lines[start : start + 16]]
    with open(DATA / 'mndot_application_rates.csv', newline='', encoding='utf-8') as stream:
        records = list(csv.DictReader(stream))
    assert len(records) == len(printed) == 16
    for record, cells in zip(records, printed, strict=True):
        assert cells[1:3] == [record['condition_label'], record['action']]
        assert cells[3:7] == [record[material.value] for material in Material]
        if cells[0]:
            assert cells[0].replace('~', '°') == record['temp_label']

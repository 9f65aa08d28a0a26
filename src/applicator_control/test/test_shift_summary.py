"""The shift report's totals on a simulated drive with known truth, and its map."""

from __future__ import annotations

from pathlib import Path

import pytest

from applicator_control.treatment_record.shift_report import main
from applicator_control.treatment_record.shift_summary import summarize, summary_lines
from snowplow_runtime.units import METRES_PER_MILE, fahrenheit_to_celsius


def test_totals_and_time_below_15_f_match_the_drive(drive, records):
    summary = summarize('shift', records, runs=1)
    a = summary.account
    assert a.distance_m == pytest.approx(drive.distance(drive.duration_s), rel=1e-4)
    assert a.lane_miles_treated == pytest.approx(drive.true_treated_m() / METRES_PER_MILE,
                                                 rel=1e-3)
    for material, pounds in drive.true_pounds().items():
        assert a.pounds[material] == pytest.approx(pounds, rel=2e-3)
    # pavement -12 + 4 sin(t / 200) °C crosses 15 °F (-9.44 °C) once, at t = 200 asin(0.639)
    cold_truth = 200.0 * 0.6930
    assert fahrenheit_to_celsius(15.0) == pytest.approx(-12.0 + 4.0 * 0.6389, abs=1e-3)
    assert summary.time_below_cold_s == pytest.approx(cold_truth, abs=2.0)
    assert summary.driven_s == pytest.approx(drive.duration_s, abs=0.01)
    assert summary.mu_min == pytest.approx(0.23, abs=0.005)
    assert 0.2 < summary.mu_percentiles[0] < 0.3 and 0.75 < summary.mu_percentiles[2] < 0.85
    assert summary.low_friction_m == pytest.approx(a.treated_m, rel=0.1)
    assert sum(summary.decision_m.values()) == pytest.approx(a.distance_m)


def test_the_report_text_names_every_total(records):
    text = '\n'.join(summary_lines(summarize('shift', records, runs=2)))
    for words in ('km', 'lane-miles', 'salt_brine_prewet', 'winter_sand', 'below 15 °F',
                  'mean μ', '2 logger run(s)', 'flagged road'):
        assert words in text, words
    assert summary_lines(summarize('empty', [], runs=1)) == ['shift empty: no segments recorded']


def test_the_command_writes_the_map_and_refuses_a_foreign_file(shift_file: Path, capsys):
    path, tmp_path = shift_file, shift_file.parent
    assert main([str(path), '--csv', str(tmp_path / 'shift.csv')]) == 0
    assert (tmp_path / 'shift_report.png').stat().st_size > 20_000
    assert 'material placed' in capsys.readouterr().out
    (tmp_path / 'notes.gpkg').write_text('not a record')
    assert main([str(tmp_path / 'notes.gpkg')]) == 1
    err = capsys.readouterr().err
    assert err.startswith('shift_report: error:') and err.count('\n') == 1

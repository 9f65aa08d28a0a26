"""The shift report's HTML page: its treated stretches against the drive's truth, and a
page that fetches nothing."""

from __future__ import annotations

import base64
from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path

import pytest

from applicator_control.treatment_record.fix_track import haversine_m
from applicator_control.treatment_record.geopackage import TreatmentRecord
from applicator_control.treatment_record.html_report import render, treated_stretches
from applicator_control.treatment_record.shift_report import main
from applicator_control.treatment_record.shift_summary import summarize, summary_lines
from snowplow_runtime.units import METRES_PER_MILE

PNG = b'\x89PNG\r\n\x1a\n not a real picture'
VOID = {'meta', 'img', 'br', 'hr', 'input', 'link'}


class Page(HTMLParser):
    """Tags, the attributes that load something, and the text of each element id."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.sources: list[str] = []
        self.text: dict[str, str] = {}
        self.cells: list[list[str]] = []
        self._open: list[tuple[str, str]] = []  # (tag, id) of the open elements
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        attrs = dict(attrs)
        self.sources += [attrs[a] for a in ('src', 'href') if a in attrs]
        if tag not in VOID:
            self._open.append((tag, attrs.get('id', '')))
        if tag == 'tr':
            self.cells.append([])

    def handle_endtag(self, tag):
        self._open.pop()

    def handle_data(self, data):
        for _, element in self._open:
            if element:
                self.text[element] = self.text.get(element, '') + data
        if self._open and self._open[-1][0] in ('td', 'th'):
            self.cells[-1].append(data)


def test_each_on_stretch_of_the_drive_is_one_row_with_its_true_pounds_and_place(drive,
                                                                                 records):
    stretches = treated_stretches(records)
    assert [s.material for s in stretches] == [s.material for s in drive.spreading]
    for stretch, truth in zip(stretches, drive.spreading, strict=True):
        road = drive.distance(truth.end_s) - drive.distance(truth.start_s)
        assert stretch.start_time - drive.t0 == pytest.approx(truth.start_s, abs=0.01)
        assert stretch.end_time - drive.t0 == pytest.approx(truth.end_s, abs=0.01)
        assert stretch.treated_m == pytest.approx(road, rel=2e-3)
        assert stretch.pounds == pytest.approx(
            truth.rate_lb_per_lane_mile * road / METRES_PER_MILE, rel=2e-3)
        where = drive.route.position(drive.distance(truth.start_s))
        assert haversine_m(stretch.start, where) < 5.0
        assert 0.2 < stretch.mu_mean < 0.3  # icy while ON
    assert sum(s.pounds for s in stretches) == pytest.approx(
        summarize('shift', records, runs=1).account.total_lb, rel=1e-12)


def test_the_page_holds_the_totals_the_picture_and_a_row_per_stretch_and_fetches_nothing(
        drive, records):
    summary = summarize('shift', records, runs=1)
    page = Page(render(summary, records, PNG))
    assert page.text['totals'] == '\n'.join(summary_lines(summary))
    assert not {'script', 'link', 'iframe', 'object'} & set(page.tags)
    image, = page.sources
    assert base64.b64decode(image.removeprefix('data:image/png;base64,')) == PNG
    rows = page.cells[1:]  # after the heading
    assert len(rows) == len(treated_stretches(records)) == len(drive.spreading)
    assert rows[1][6] == 'winter_sand'
    assert sum(float(row[7]) for row in rows) == pytest.approx(summary.account.total_lb,
                                                               abs=0.01)


def test_a_record_without_material_and_a_hostile_name_are_shown_as_text(records):
    dry = [replace(r, material_lb=0.0, material='', applicator_on=False, treated_m=0.0)
           for r in records]
    page = Page(render(summarize('<b>shift</b>', dry, runs=1), dry, PNG))
    assert page.cells[1:] == [['no material placed']]
    assert 'b' not in page.tags and page.text['totals'].startswith('shift <b>shift</b>:')
    odd = [replace(r, material='<img src=http://x>') for r in records]
    page = Page(render(summarize('shift', odd, runs=1), odd, PNG))
    assert page.tags.count('img') == 1 and len(page.sources) == 1
    assert page.cells[1][6] == '<img src=http://x>'


def test_the_command_writes_the_page_and_refuses_it_without_the_picture(shift_file: Path,
                                                                        capsys):
    path, tmp_path = shift_file, shift_file.parent
    html = tmp_path / 'report' / 'shift.html'
    assert main([str(path), '--html', str(html)]) == 0
    page = Page(html.read_text(encoding='utf-8'))
    image, = page.sources
    assert base64.b64decode(image.split(',', 1)[1]) == \
        (tmp_path / 'shift_report.png').read_bytes()
    assert f'html: {html}' in capsys.readouterr().out
    with pytest.raises(SystemExit) as error:
        main([str(path), '--html', str(html), '--no-png'])
    assert error.value.code == 2
    assert 'cannot go with --no-png' in capsys.readouterr().err


def test_an_empty_record_says_that_it_writes_no_page(tmp_path: Path, capsys):
    path, html = tmp_path / 'empty.gpkg', tmp_path / 'empty.html'
    TreatmentRecord(path).close()
    assert main([str(path), '--html', str(html)]) == 0
    assert f'html: {html} not written, the record has no segment' in capsys.readouterr().out
    assert not html.exists()

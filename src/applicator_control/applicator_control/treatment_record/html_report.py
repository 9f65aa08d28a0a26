"""The shift report as one HTML file that opens without the internet.

The totals of `shift_summary`, the report's PNG inlined as a data URI, and a table of
the treated stretches: consecutive segments that placed the same material, merged, with
where they began (GNSS), their length, pounds, μ and pavement temperature. No script,
font or style sheet is fetched from anywhere.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from dataclasses import dataclass
from html import escape
import math
from pathlib import Path

import numpy as np

from applicator_control.treatment_record.geopackage import iso_time
from applicator_control.treatment_record.segmenter import SegmentRecord
from applicator_control.treatment_record.shift_summary import (
    ShiftSummary,
    min_mean,
    summary_lines,
)
from snowplow_runtime.units import celsius_to_fahrenheit

CONTIGUOUS_M = 0.01
"""m of odometer between two segments that still count as one stretch."""


@dataclass(frozen=True)
class TreatedStretch:
    """Consecutive segments that placed one material."""

    material: str
    start_time: float
    end_time: float
    start_m: float
    end_m: float
    treated_m: float
    pounds: float
    mu_mean: float            # length-weighted over the segments' means; NaN if none
    pavement_temp_c: float    # duration-weighted; NaN if none
    start: tuple[float, float] | None  # (lat, lon) of the first segment with a fix


def _mean(values: Sequence[float], weights: Sequence[float]) -> float:
    return min_mean(np.array(values, dtype=float), np.array(weights, dtype=float))[1]


def treated_stretches(records: Sequence[SegmentRecord]) -> list[TreatedStretch]:
    """The segments that placed material (`material_lb` > 0), merged while they follow each
    other on the odometer with the same material."""
    groups: list[list[SegmentRecord]] = []
    for r in records:
        if not r.material_lb > 0.0:
            continue
        last = groups[-1][-1] if groups else None
        if last is not None and last.material == r.material and \
                abs(last.start_distance_m + last.length_m - r.start_distance_m) < CONTIGUOUS_M:
            groups[-1].append(r)
        else:
            groups.append([r])
    return [TreatedStretch(
        material=g[0].material, start_time=g[0].start_time, end_time=g[-1].end_time,
        start_m=g[0].start_distance_m, end_m=g[-1].start_distance_m + g[-1].length_m,
        treated_m=sum(r.treated_m for r in g), pounds=sum(r.material_lb for r in g),
        mu_mean=_mean([r.mu_mean for r in g], [r.length_m for r in g]),
        pavement_temp_c=_mean([r.pavement_temp_c for r in g], [r.duration_s for r in g]),
        start=next((r.path[0] for r in g if r.path), None)) for g in groups]


def _number(value: float, digits: int) -> str:
    return f'{value:.{digits}f}' if math.isfinite(value) else '–'


def _stretch_row(s: TreatedStretch) -> str:
    where = f'{s.start[0]:.6f}, {s.start[1]:.6f}' if s.start else 'no fix'
    cells = (iso_time(s.start_time), iso_time(s.end_time), _number(s.start_m / 1000.0, 3),
             _number(s.end_m / 1000.0, 3), where, _number(s.treated_m, 1), s.material,
             _number(s.pounds, 2), _number(s.mu_mean, 2),
             _number(celsius_to_fahrenheit(s.pavement_temp_c), 1))
    return '<tr>' + ''.join(f'<td>{escape(c)}</td>' for c in cells) + '</tr>'


STYLE = """body{font-family:sans-serif;margin:1.5em;color:#222}
pre{background:#f4f4f4;padding:.8em;overflow-x:auto}
img{max-width:100%;height:auto;border:1px solid #ccc}
table{border-collapse:collapse;font-size:.9em}
th,td{border:1px solid #bbb;padding:.25em .5em;text-align:right}
th{background:#e8e8e8}"""
ALT = 'track coloured by μ, treated stretches marked; μ and temperatures along the route'
HEADINGS = ('start (UTC)', 'end (UTC)', 'from [km]', 'to [km]', 'start lat, lon',
            'treated [m]', 'material', 'placed [lb]', 'μ mean', 'pavement [°F]')


def render(summary: ShiftSummary, records: Sequence[SegmentRecord], png: bytes) -> str:
    """The page: totals, the map and profiles (`png`, inlined), the treated stretches."""
    stretches = treated_stretches(records)
    title = escape(f'Treatment record of {summary.shift}')
    image = base64.b64encode(png).decode('ascii')
    rows = '\n'.join(_stretch_row(s) for s in stretches) or \
        f'<tr><td colspan="{len(HEADINGS)}">no material placed</td></tr>'
    head = ''.join(f'<th>{escape(h)}</th>' for h in HEADINGS)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>{STYLE}</style></head>
<body>
<h1>{title}</h1>
<pre id="totals">{escape(chr(10).join(summary_lines(summary)))}</pre>
<img id="map" alt="{ALT}" src="data:image/png;base64,{image}">
<h2>Treated stretches ({len(stretches)}, {summary.account.total_lb:.1f} lb)</h2>
<table id="stretches"><thead><tr>{head}</tr></thead>
<tbody>
{rows}
</tbody></table>
</body></html>
"""


def write_html(summary: ShiftSummary, records: Sequence[SegmentRecord], png: Path,
               path: Path) -> None:
    """Write the page to `path`, inlining the report's PNG at `png`."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render(summary, records, png.read_bytes()), encoding='utf-8')

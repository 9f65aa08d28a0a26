"""shift_report: the totals of a shift's treatment record, its map and a CSV export.

Prints distance, lane-miles treated, pounds by material, time below 15 °F and friction
statistics; writes a PNG with the track coloured by μ (treated stretches marked) and μ
and temperature along the route; `--html` writes one page with the totals, that picture and
the treated stretches, which opens without the internet; `--csv` exports the segments for
AVL/MDSS imports. A file that is not a treatment record gives one line on stderr and exit
code 1.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import math
from pathlib import Path
import sys

from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator
import numpy as np

from applicator_control.errors import RecordError
from applicator_control.treatment_record.csv_export import export_csv
from applicator_control.treatment_record.geopackage import TreatmentRecord
from applicator_control.treatment_record.html_report import write_html
from applicator_control.treatment_record.segmenter import SegmentRecord
from applicator_control.treatment_record.shift_summary import (
    COLD_BELOW_F,
    MU_LOW,
    ShiftSummary,
    summarize,
    summary_lines,
)
from snowplow_runtime.units import celsius_to_fahrenheit, fahrenheit_to_celsius


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='shift_report', description=__doc__.split('\n\n')[0])
    parser.add_argument('record', type=Path, help='the shift GeoPackage (treatment_logger_node)')
    parser.add_argument('--png', type=Path, default=None, metavar='PATH',
                        help='map and profiles (default: <record>_report.png next to it)')
    parser.add_argument('--no-png', action='store_true', help='totals only, no picture')
    parser.add_argument('--csv', type=Path, default=None, metavar='PATH',
                        help='also export the segments as CSV')
    parser.add_argument('--html', type=Path, default=None, metavar='PATH',
                        help='also write the report as one self-contained HTML page')
    args = parser.parse_args(argv)
    if args.html and args.no_png:
        parser.error('--html inlines the picture: it cannot go with --no-png')
    return args


def _frame(ax: Axes, points: list[tuple[float, float]]) -> None:
    """Equal scale in metres, and at least half as high as wide (or the reverse), so a
    straight road still shows as a map."""
    lats, lons = [p[0] for p in points], [p[1] for p in points]
    scale = math.cos(math.radians(sum(lats) / len(lats)))
    half_x = max((max(lons) - min(lons)) * scale, 1e-4) / 2 * 1.1
    half_y = max(max(lats) - min(lats), 1e-4) / 2 * 1.1
    half_x, half_y = max(half_x, half_y / 2), max(half_y, half_x / 2)
    centre_x, centre_y = (max(lons) + min(lons)) / 2, (max(lats) + min(lats)) / 2
    ax.set_xlim(centre_x - half_x / scale, centre_x + half_x / scale)
    ax.set_ylim(centre_y - half_y, centre_y + half_y)
    ax.set_aspect(1.0 / scale)
    ax.ticklabel_format(useOffset=False)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.tick_params(axis='x', labelrotation=20)


def plot(summary: ShiftSummary, records: Sequence[SegmentRecord], path: Path) -> None:
    """The track coloured by μ with treated stretches marked, then μ and the pavement and
    air temperatures along the route, in one PNG."""
    import matplotlib

    matplotlib.use('Agg')
    from matplotlib.collections import LineCollection
    import matplotlib.pyplot as plt

    figure, (map_ax, mu_ax, temp_ax) = plt.subplots(
        3, 1, figsize=(10, 11), gridspec_kw={'height_ratios': [3, 1.2, 1.2]})
    cmap, norm = plt.get_cmap('RdYlBu'), plt.Normalize(0.0, 1.0)
    tracked = [r for r in records if len(r.path) >= 2]
    if tracked:
        lines = [[(lon, lat) for lat, lon in r.path] for r in tracked]
        treated = [line for line, r in zip(lines, tracked, strict=True) if r.treated_m > 0]
        map_ax.add_collection(LineCollection(treated, colors='tab:green', linewidths=9,
                                             alpha=0.45, label='treated (relay ON)'))
        mu = np.array([r.mu_mean for r in tracked])
        colours = [cmap(norm(m)) if math.isfinite(m) else (0.6, 0.6, 0.6, 1.0) for m in mu]
        map_ax.add_collection(LineCollection(lines, colors=colours, linewidths=3))
        start, end = tracked[0].path[0], tracked[-1].path[-1]
        map_ax.plot(start[1], start[0], 'k^', ms=8, label='start')
        map_ax.plot(end[1], end[0], 'ks', ms=7, label='end')
        _frame(map_ax, [p for r in tracked for p in r.path])
        bar = figure.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=map_ax,
                              shrink=0.8)
        bar.set_label('μ, segment mean (grey: no valid estimate)')
        map_ax.legend(loc='best', fontsize=8)
    else:
        map_ax.text(0.5, 0.5, 'no GNSS fix in this shift: no track', ha='center',
                    va='center', transform=map_ax.transAxes)
    map_ax.set_xlabel('longitude [°]')
    map_ax.set_ylabel('latitude [°]')
    a = summary.account
    pounds = ', '.join(f'{m} {lb:.0f} lb' for m, lb in sorted(a.pounds.items())) or 'none'
    map_ax.set_title(f'{summary.shift}: {a.distance_m / 1000.0:.2f} km driven, '
                     f'{a.lane_miles_treated:.2f} lane-miles treated\nmaterial: {pounds}',
                     fontsize=10)

    km = np.array([[r.start_distance_m, r.start_distance_m + r.length_m] for r in records])
    km /= 1000.0

    def steps(values: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        return km.ravel(), np.repeat(np.asarray(values, dtype=float), 2)

    for ax in (mu_ax, temp_ax):
        for (start_km, end_km), r in zip(km, records, strict=True):
            if r.treated_m > 0:
                ax.axvspan(start_km, end_km, color='tab:green', alpha=0.15, lw=0)
    mu_ax.plot(*steps([r.mu_mean for r in records]), lw=1.0, color='tab:blue',
               label='μ mean')
    mu_ax.plot(*steps([r.mu_min for r in records]), lw=0.6, color='tab:blue', alpha=0.5,
               label='μ min')
    mu_ax.axhline(MU_LOW, color='tab:red', lw=0.6, ls=':', label=f'low below {MU_LOW:g}')
    mu_ax.set_ylabel('μ')
    mu_ax.set_ylim(0.0, 1.05)
    mu_ax.legend(loc='lower left', fontsize=8, ncols=3)

    temp_ax.plot(*steps([celsius_to_fahrenheit(r.pavement_temp_c) for r in records]),
                 color='k', lw=1.0, label='pavement')
    temp_ax.plot(*steps([celsius_to_fahrenheit(r.air_temp_c) for r in records]),
                 color='tab:orange', lw=1.0, label='air')
    temp_ax.axhline(COLD_BELOW_F, color='tab:red', lw=0.6, ls=':',
                    label=f'{COLD_BELOW_F:g} °F: spot treatment below')
    temp_ax.set_ylabel('temperature [°F]')
    celsius = temp_ax.secondary_yaxis('right', functions=(fahrenheit_to_celsius,
                                                          celsius_to_fahrenheit))
    celsius.set_ylabel('[°C]')
    temp_ax.set_xlabel('route distance [km] (shaded: treated)')
    temp_ax.legend(loc='lower left', fontsize=8, ncols=3)
    for ax in (mu_ax, temp_ax):
        ax.set_xlim(km[0, 0], km[-1, 1])
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        with TreatmentRecord(args.record, read_only=True) as record:
            records = [s.record for s in record.segments()]
            summary = summarize(args.record.stem, records, record.runs())
            if args.csv:
                export_csv(record, args.csv)
    except (RecordError, OSError) as error:
        print(f'shift_report: error: {error}', file=sys.stderr)
        return 1
    print('\n'.join(summary_lines(summary)))
    if args.csv:
        print(f'  csv: {args.csv}')
    if records and not args.no_png:
        png = args.png or args.record.with_name(f'{args.record.stem}_report.png')
        plot(summary, records, png)
        print(f'  map: {png}')
        if args.html:
            write_html(summary, records, png, args.html)
            print(f'  html: {args.html}')
    elif args.html:
        print(f'  html: {args.html} not written, the record has no segment')
    return 0


if __name__ == '__main__':
    sys.exit(main())

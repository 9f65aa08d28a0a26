"""CSV export of a treatment record for AVL/MDSS imports: one row per segment, the
GeoPackage's columns with the geometry as its start and end points (and WKT)."""

from __future__ import annotations

import csv
from pathlib import Path

from applicator_control.treatment_record.geopackage import COLUMNS, TreatmentRecord, segment_row


def export_csv(record: TreatmentRecord, path: Path) -> int:
    """Write every segment of `record` to `path`; returns the number of rows."""
    names = ['fid', *COLUMNS, 'wkt']
    count = 0
    with path.open('w', newline='', encoding='utf-8') as out:
        writer = csv.DictWriter(out, fieldnames=names)
        writer.writeheader()
        for stored in record.segments():
            row = segment_row(stored.record, stored.run)
            points = ', '.join(f'{lon:.7f} {lat:.7f}' for lat, lon in stored.record.path)
            writer.writerow({'fid': stored.fid, **{k: _cell(v) for k, v in row.items()},
                             'wkt': f'LINESTRING ({points})' if points else ''})
            count += 1
    return count


def _cell(value: object) -> object:
    """Empty for NULL, 1/0 for booleans."""
    if value is None:
        return ''
    return int(value) if isinstance(value, bool) else value

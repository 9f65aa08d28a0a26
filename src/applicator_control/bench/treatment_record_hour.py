"""A one-hour shift's treatment record: written, opened by ogrinfo and reported.

    python src/applicator_control/bench/treatment_record_hour.py [--hours 1]

Runs a simulated drive (`TreatmentDrive`, 120 s laps) through the segmenter and the
GeoPackage writer as the node does, one durable commit per segment, then opens the file
with GDAL's `ogrinfo` and summarises it with `shift_report` (map and HTML page), and
prints the file size, the times and the totals against the drive's truth.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile
import time

from applicator_control.treatment_record.accounting import MaterialAccount
from applicator_control.treatment_record.geopackage import TreatmentRecord
from applicator_control.treatment_record.shift_report import main as shift_report
from applicator_control.treatment_record.simulated_drive import TreatmentDrive, record_drive


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--hours', type=float, default=1.0)
    args = parser.parse_args()
    drive = TreatmentDrive(time.time() - 3600.0 * args.hours,
                           laps=round(3600.0 * args.hours / TreatmentDrive.LAP_S))
    records = record_drive(drive)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'shift_hour.gpkg'
        start = time.perf_counter()
        with TreatmentRecord(path) as record:
            run = record.start_run(drive.t0, {})
            commits = []
            for r in records:
                t = time.perf_counter()
                record.append(r, run)
                commits.append(time.perf_counter() - t)
        written_s = time.perf_counter() - start
        commits.sort()
        km = drive.distance(drive.duration_s) / 1000
        size_mb = path.stat().st_size / 1e6
        print(f'{drive.duration_s / 3600:.2f} h drive, {km:.1f} km: {len(records)} segments, '
              f'{size_mb:.2f} MB; written in {written_s:.1f} s, commit median '
              f'{1e3 * commits[len(commits) // 2]:.1f} ms, max {1e3 * commits[-1]:.1f} ms')
        ogrinfo = shutil.which('ogrinfo')
        if ogrinfo:
            t = time.perf_counter()
            out = subprocess.run([ogrinfo, '-ro', '-so', '-al', str(path)], capture_output=True,
                                 text=True, check=True).stdout
            count = out.split('Feature Count: ')[1].split()[0]
            print(f'ogrinfo -so -al: {count} features in {time.perf_counter() - t:.2f} s')
        html = Path(tmp) / 'shift_hour.html'
        t = time.perf_counter()
        shift_report([str(path), '--png', str(Path(tmp) / 'map.png'), '--html', str(html)])
        print(f'shift_report with the map and the HTML page: {time.perf_counter() - t:.1f} s; '
              f'page {html.stat().st_size / 1e6:.2f} MB, '
              f'{html.read_text(encoding="utf-8").count("<tr>") - 1} rows')
        account = MaterialAccount().add_all(records)
        for material, pounds in drive.true_pounds().items():
            print(f'{material}: recorded {account.pounds[material]:.2f} lb, truth {pounds:.2f} lb'
                  f' ({100 * (account.pounds[material] / pounds - 1):+.3f} %)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

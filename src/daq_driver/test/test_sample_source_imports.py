"""Only the simulator source loads scipy: daq_node with a recorded source does not."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys

import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
SCIPY_MODULES = "sorted(m for m in sys.modules if m.split('.')[0] == 'scipy')"


def loaded_scipy_modules(code: str) -> int:
    """Number of scipy modules loaded after running ``code`` in a fresh interpreter."""
    result = subprocess.run(
        [sys.executable, '-c', f'import sys\n{code}\nprint(len({SCIPY_MODULES}))'],
        cwd=PACKAGE_ROOT, capture_output=True, text=True, check=True,
    )
    return int(result.stdout.strip().splitlines()[-1])


def test_daq_node_with_a_csv_source_does_not_import_scipy(tmp_path):
    pytest.importorskip('rclpy')
    csv = tmp_path / 'run.csv'
    lines = ['time_s,lateral_force_n,lateral_accel_mps2,vertical_accel_mps2,speed_mps']
    lines += [f'{i / 400.0},1200.0,0.1,9.81,15.0' for i in range(40)]
    csv.write_text('\n'.join(lines) + '\n')
    code = (
        'import daq_driver.daq_node\n'
        'from daq_driver.sample_sources import CsvFileSource\n'
        f'source = CsvFileSource({str(csv)!r}, 10, 400.0)\n'
        'assert len(source.read(10)) == 10\n'
    )
    assert loaded_scipy_modules(code) == 0


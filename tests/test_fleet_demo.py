"""scripts/fleet_demo.py: three fleet_link_nodes and the map service write the map."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys

from node_processes import WORKSPACE


def test_fleet_demo_writes_the_district_map(tmp_path):
    env = {**os.environ, 'PYTHONPATH': os.pathsep.join(
        [str(WORKSPACE / 'scripts'), str(WORKSPACE / 'tests'), os.environ.get('PYTHONPATH', '')])}
    done = subprocess.run([sys.executable, str(WORKSPACE / 'scripts' / 'fleet_demo.py'),
                           '--out-dir', str(tmp_path), '--segments', '12'],
                          capture_output=True, text=True, timeout=180, env=env)
    assert done.returncode == 0, done.stdout + done.stderr
    assert '36 of 36 segments stored' in done.stdout
    features = json.loads((tmp_path / 'district.geojson').read_text())['features']
    trucks = {f['properties']['truck'] for f in features if f['properties']['kind'] == 'segment'}
    assert trucks == {'plow_1', 'plow_2', 'plow_3'}
    assert (tmp_path / 'district.png').stat().st_size > 10_000
    with sqlite3.connect(tmp_path / 'district.gpkg') as gpkg:
        assert gpkg.execute('SELECT count(*) FROM fleet_segments').fetchone()[0] == 36

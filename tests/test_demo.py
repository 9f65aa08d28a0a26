"""The demo (scripts/demo.py): unattended on a short drive, and stopped by SIGINT half-way.

Each test runs the demo as its own process on a ~15 s dry -> ice -> dry scenario written
to the test's tmp directory, with the plot going there too; the simulated J1939 bus and
GNSS receiver drive it too, and the treatment record takes its positions from gnss_node.
"""

from __future__ import annotations

import os
from pathlib import Path
import re
import signal
import sqlite3
import subprocess
import sys
import threading
import time

from graph_runner import LEAD_IN_S, Stretch, write_scenario
from matplotlib import image
import numpy as np
import pytest

from snowplow_runtime.units import mph_to_mps

from node_processes import WORKSPACE

DEMO = WORKSPACE / 'scripts' / 'demo.py'
ROAD = (Stretch('dry_asphalt', 50.0), Stretch('ice', 60.0), Stretch('dry_asphalt', 30.0))
SPEED_MPH = 30.0
LEAD_IN_M = LEAD_IN_S * mph_to_mps(SPEED_MPH)
"""m of road before the first stretch, which discovery may cost the friction chain"""
STATUS = re.compile(r'\d+\.\d s +\d+\.\d mph +μ (\d\.\d\d|----) +(LOW|ok) +'
                    r'pavement +10\.0 °F \( *-12\.2 °C\) +relay (ON|OFF)')


class Demo:
    """scripts/demo.py running on a short scenario; its output is collected as it comes."""

    def __init__(self, tmp_path: Path) -> None:
        scenario = write_scenario(tmp_path / 'short_ice.yaml', SPEED_MPH, ROAD, seed=3,
                                  transition_m=10.0)
        self.plot = tmp_path / 'results' / 'short_ice.png'
        self.proc = subprocess.Popen(
            [sys.executable, str(DEMO), '--scenario', str(scenario),
             '--results-dir', str(self.plot.parent)],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self._lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self._lines.append(line)

    @property
    def output(self) -> str:
        return ''.join(self._lines)

    def wait_for(self, text: str, timeout_s: float) -> bool:
        """Wait until the demo has printed `text` (False: it exited or timed out first)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.proc.poll() is None:
            if text in self.output:
                return True
            time.sleep(0.1)
        return text in self.output

    def finish(self, timeout_s: float) -> int:
        """The demo's exit code once it has ended and its output is all read."""
        code = self.proc.wait(timeout=timeout_s)
        self._reader.join(timeout=5)
        return code

    def node_groups(self) -> set[int]:
        """Process groups of the demo's children (each node is started in its own)."""
        groups = set()
        for stat in Path('/proc').glob('[0-9]*/stat'):
            try:
                fields = stat.read_text().rsplit(')', 1)[1].split()
            except OSError:  # exited meanwhile
                continue
            if int(fields[1]) == self.proc.pid:  # ppid; fields[2] is its process group
                groups.add(int(fields[2]))
        return groups

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def alive(group: int) -> bool:
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return False
    return True


def test_the_demo_drives_the_scenario_unattended_and_plots_it(tmp_path):
    demo = Demo(tmp_path)
    try:
        code = demo.finish(timeout_s=75)
    finally:
        demo.kill()
    out = demo.output
    assert code == 0, out
    for line in ('graph matched: driving short_ice', 'end of the scenario',
                 'summary of short_ice, pavement 10 °F', 'drove ',
                 'friction estimated from', 'decision LOW at', 'detection delay', 'decision ok',
                 'm of low-friction road under the spreader', 'm on high-friction road',
                 'relay OFF at the end', 'all 10 nodes stopped cleanly, relay OFF',
                 'shift short_ice:', 'material placed', 'lane-miles'):
        assert line in out, f'{line!r} missing from:\n{out}'
    assert STATUS.search(out), f'no status line in:\n{out}'
    assert demo.plot.is_file(), out
    assert demo.plot.stat().st_size > 20_000
    pixels = image.imread(demo.plot)
    assert pixels.shape[0] > 500 and pixels.shape[1] > 800
    assert np.std(pixels[..., :3]) > 0.05, 'the plot is blank'
    # the treatment record of the drive, its map and its CSV
    record = demo.plot.with_suffix('.gpkg')
    db = sqlite3.connect(f'file:{record}?mode=ro', uri=True)
    (driven, treated), = db.execute('SELECT sum(length_m), sum(treated_m) '
                                    'FROM treatment_segments').fetchall()
    (segments, placed), = db.execute('SELECT count(*), count(geom) FROM treatment_segments '
                                     'WHERE (flags & 1) = 0').fetchall()  # Flag.NO_FIX
    db.close()
    drove = float(out.split('drove ')[1].split(' m')[0])
    # the wheel's track counts from the DAQ's first sample, the record from the first
    # friction estimate: later when discovery matched daq_node late, within the lead-in
    estimated_from = float(out.split('friction estimated from ')[1].split(' m')[0])
    assert 0.0 <= estimated_from < LEAD_IN_M
    assert driven == pytest.approx(drove - estimated_from, abs=1.0)
    assert treated > 20.0, 'the spread over the ice is not in the record'
    assert placed == segments > 0, 'no segment has a position from gnss_node'
    assert demo.plot.with_name('short_ice_shift.png').stat().st_size > 20_000
    assert demo.plot.with_name('short_ice.csv').is_file()
    assert 'data:image/png;base64,' in demo.plot.with_name('short_ice.html').read_text()


def test_sigint_stops_every_node_and_the_relay_ends_off(tmp_path):
    demo = Demo(tmp_path)
    groups: set[int] = set()
    left: set[int] = set()
    try:
        assert demo.wait_for('graph matched: driving', timeout_s=45), demo.output
        groups = demo.node_groups()
        assert len(groups) == 10, f'expected the 10 nodes as children, got {groups}'
        time.sleep(3.0)
        demo.proc.send_signal(signal.SIGINT)
        code = demo.finish(timeout_s=45)
    finally:
        demo.kill()
        left = set(filter(alive, groups))
        for group in left:
            os.killpg(group, signal.SIGKILL)
    out = demo.output
    assert code == 0, out
    assert 'SIGINT: stopping every node' in out, out
    assert 'relay OFF at the end' in out, out
    assert 'end of the scenario' not in out, 'stopped too late to test an interruption'
    assert not left, f'process groups left running: {left}'

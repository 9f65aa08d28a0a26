"""CPU of treatment_logger_node at 400 Hz input, in real time, measured from /proc.

    python src/applicator_control/bench/treatment_logger_cpu.py [--duration 60]

Starts the installed logger on a fresh record file, feeds it a simulated drive in real
time from this process (friction estimates at 400 samples/s in batches of 10, decisions
and relay states at 10 Hz, commands at 5 Hz, fixes at 5 Hz, temperatures at 1 Hz) and
prints the logger's CPU time per wall second over the drive, after a warm-up, with the
segments it wrote. Target: at most 5 % of one core.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import random
import sqlite3
import sys
import tempfile
import time

WORKSPACE = Path(__file__).resolve().parents[3]
for _folder in ('scripts', 'tests'):
    if str(WORKSPACE / _folder) not in sys.path:
        sys.path.insert(0, str(WORKSPACE / _folder))

from treatment_feed import DriveFeed  # noqa: E402

from applicator_control.treatment_record.simulated_drive import (  # noqa: E402
    TreatmentDrive,
)

from node_processes import interrupt, start  # noqa: E402
from topic_probe import TopicProbe  # noqa: E402

WARM_UP_S = 5.0
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, s."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='s of drive measured')
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(101, 200)))
    laps = math.ceil((args.duration + WARM_UP_S) / TreatmentDrive.LAP_S)
    drive = TreatmentDrive(time.time(), laps=laps)
    events = [e for e in drive.events() if e.stamp < drive.t0 + WARM_UP_S + args.duration]
    warm = [e for e in events if e.stamp < drive.t0 + WARM_UP_S]
    measured = events[len(warm):]
    with tempfile.TemporaryDirectory() as tmp, TopicProbe('cpu_probe') as probe:
        proc = start('applicator_control', 'treatment_logger_node', '--ros-args',
                     '-p', f'record_file:={tmp}/bench.gpkg')
        try:
            feed = DriveFeed(probe)
            if not probe.wait_for(feed.matched, 30):
                print('the logger never subscribed', file=sys.stderr)
                return 1
            feed.send(warm, 1.0)
            cpu0, wall0 = cpu_seconds(proc.pid), time.monotonic()
            feed.send(measured, 1.0)
            cpu1, wall1 = cpu_seconds(proc.pid), time.monotonic()
        finally:
            code, _ = interrupt(proc)
        db = sqlite3.connect(f'{tmp}/bench.gpkg')
        segments, gaps = db.execute('SELECT count(*), sum(sample_gap) FROM treatment_segments'
                                    ).fetchone()
        db.close()
    samples = sum(len(e.values['speed']) for e in measured if e.kind == 'samples')
    share = (cpu1 - cpu0) / (wall1 - wall0)
    print(f'treatment_logger_node: {100 * share:.1f} % of one core over {wall1 - wall0:.1f} s '
          f'({samples / (wall1 - wall0):.0f} samples/s in, {len(measured) / (wall1 - wall0):.0f}'
          f' messages/s); {segments} segments written, {gaps or 0} with a sample gap; '
          f'exit {code}')
    return 0 if code == 0 else 1


if __name__ == '__main__':
    sys.exit(main())

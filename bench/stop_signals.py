"""What two SIGINTs 50 ms apart do to a starting node, by the stage the first one meets.

    python bench/stop_signals.py [--nodes filter_node,daq_node,relay_node] [--repeat 3]
                                 [--reexec]

Starts installed node executables and sends SIGINT at fixed delays after the start, the
second 50 ms later. The stage is read from /proc just before the first signal:
`bootstrap` (the first interpreter, before ros-wheels-bootstrapper re-executes Python;
only with --reexec: a node started from Python in this venv inherits the bootstrapped
environment and is not re-executed), then `no handler` (SIGINT at its default),
`python handler` (CPython's KeyboardInterrupt), `caught` (the entry point's flag). Prints
the exit codes and tracebacks per stage, and when each stage was first seen.
"""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
import os
from pathlib import Path
import signal
import statistics
import subprocess
import time

from _paths import isolate_dds  # also puts scripts/ and tests/ on sys.path
from node_processes import catches, finish, start
from snowplow_graph import GRAPH

DELAYS_S = (0.0, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12, 0.2, 0.4)
GAP_S = 0.05
PACKAGES = {name: package for package, name in [*GRAPH, ('piezo_analysis', 'slip_angle_node')]}


def stage(proc: subprocess.Popen) -> str:
    try:
        environ = Path(f'/proc/{proc.pid}/environ').read_bytes()
    except OSError:
        return 'exited'
    if b'_ROS_WHEELS_BOOTSTRAP_COMPLETE=' not in environ:
        return 'bootstrap'
    if catches(proc, signal.SIGTERM):
        return 'caught'
    return 'python handler' if catches(proc, signal.SIGINT) else 'no handler'


def one(name: str, delay_s: float) -> tuple[str, str, dict[str, float]]:
    proc = start(PACKAGES[name], name)
    started = time.monotonic()
    reached: dict[str, float] = {}
    while (now := time.monotonic() - started) < delay_s:
        reached.setdefault(stage(proc), now)
    at = stage(proc)
    proc.send_signal(signal.SIGINT)
    time.sleep(GAP_S)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    code, output = finish(proc, timeout=30)
    outcome = f'exit {code}' + (', traceback' if 'Traceback' in output else '')
    return at, outcome, reached


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--nodes', default='filter_node,daq_node,relay_node')
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--reexec', action='store_true',
                        help='start the nodes as a shell would: re-executed by the bootstrapper')
    arguments = parser.parse_args()
    isolate_dds()
    if arguments.reexec:
        os.environ.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    jobs = [(name, delay) for name in arguments.nodes.split(',') for delay in DELAYS_S
            for _ in range(arguments.repeat)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda job: one(*job), jobs))
    outcomes: dict[str, Counter] = defaultdict(Counter)
    first_seen: dict[str, list[float]] = defaultdict(list)
    for at, outcome, reached in results:
        outcomes[at][outcome] += 1
        for name, when in reached.items():
            first_seen[name].append(when)
    print(f'{len(results)} runs of {arguments.nodes}, first SIGINT at {DELAYS_S} s')
    stages = ('bootstrap', 'no handler', 'python handler', 'caught', 'exited')
    for at in stages:
        if outcomes[at]:
            print(f'  first signal in {at:14s}: {dict(outcomes[at])}')
    for name in stages[1:4]:
        if first_seen[name]:
            print(f'  {name} reached after median {statistics.median(first_seen[name]):.3f} s, '
                  f'max {max(first_seen[name]):.3f} s (of runs that lasted that long)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Bring up the snowplow graph in simulation and stop it cleanly.

Starts every node of the graph from the installed workspace, waits until all of them
have joined the ROS graph, shows a status line while they run, and stops them with
SIGINT on Ctrl-C or after --duration seconds. Exits non-zero if a node failed to start
or did not stop cleanly.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

import rclpy

from node_processes import interrupt, start, wait_until
from snowplow_graph import GRAPH


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=None,
                        help='stop by itself after this many seconds (default: until Ctrl-C)')
    args = parser.parse_args(argv)
    if args.duration is not None and args.duration <= 0:
        parser.error('--duration must be positive')
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    stop = False

    def request_stop(signum: int, _frame: object) -> None:
        nonlocal stop
        stop = True

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)

    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    observer = rclpy.create_node('snowplow_demo')
    procs = {name: start(package, name) for package, name in GRAPH}
    failed: list[str] = []
    try:
        def joined() -> set[str]:
            return set(observer.get_node_names()) & set(procs)

        if not wait_until(lambda: stop or len(joined()) == len(procs)
                          or any(p.poll() is not None for p in procs.values()), timeout=60):
            print('[demo] timed out waiting for the nodes to start', file=sys.stderr)
        started = time.monotonic()
        while not stop:
            exited = [n for n, p in procs.items() if p.poll() is not None]
            if exited:
                print(f'\n[demo] node(s) exited unexpectedly: {", ".join(exited)}',
                      file=sys.stderr)
                failed += exited
                break
            elapsed = time.monotonic() - started
            status = f'[demo] {elapsed:6.1f} s  nodes up: {len(joined())}/{len(procs)}'
            if sys.stdout.isatty():
                print(f'\r{status}', end='', flush=True)
            elif int(elapsed * 2) % 10 == 0:  # every 5 s when logging to a file
                print(status, flush=True)
            if args.duration is not None and elapsed >= args.duration:
                break
            time.sleep(0.5)
        if sys.stdout.isatty():
            print()
    finally:
        for name, proc in procs.items():
            code, output = interrupt(proc)
            if code != 0:
                failed.append(name)
                print(f'[demo] {name} exited with {code}:\n{output}', file=sys.stderr)
        observer.destroy_node()
        rclpy.try_shutdown()
    if failed:
        print(f'[demo] failed: {", ".join(sorted(set(failed)))}', file=sys.stderr)
        return 1
    print(f'[demo] all {len(procs)} nodes stopped cleanly')
    return 0


if __name__ == '__main__':
    sys.exit(main())

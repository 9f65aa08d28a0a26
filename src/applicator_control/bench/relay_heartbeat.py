"""The relay's heartbeat against the external watchdog's timeout, on this machine.

Starts relay_node (sim backend with a pin log), keeps it ON with leased commands at the
controller's 5 Hz for `--seconds`, then SIGKILLs it, and prints from the pin log (the
model of watchdog_hardware): the intervals between heartbeat edges (a gap longer than
`hardware_timeout_s` would cut a healthy spreader), the spreader's interruptions while
the node was healthy, and the time from the kill to the modelled OFF. Repeats `--runs`
times.

    python src/applicator_control/bench/relay_heartbeat.py --seconds 60 --runs 3
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import random
import signal
import sys
import tempfile
import time

import numpy as np

WORKSPACE = Path(__file__).resolve().parents[3]
for _folder in ('scripts', 'tests'):  # node_processes, topic_probe
    if str(WORKSPACE / _folder) not in sys.path:
        sys.path.insert(0, str(WORKSPACE / _folder))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(101, 200)))

from rclpy.duration import Duration  # noqa: E402

from applicator_control.qos import COMMAND_QOS, STATE_QOS  # noqa: E402
from applicator_control.watchdog_hardware import (  # noqa: E402
    heartbeat_edges,
    parse_pin_log,
    spreading_intervals,
)
from friction_msgs.msg import ApplicationCommand, ApplicatorState  # noqa: E402

from node_processes import finish, start  # noqa: E402
from topic_probe import TopicProbe  # noqa: E402

LEASE_S = 0.5
COMMAND_PERIOD_S = 0.2


def run(seconds: float, timeout_s: float, state_period_s: float) -> dict[str, float]:
    """One run: ON for `seconds`, then SIGKILL; the pin log's figures."""
    with tempfile.TemporaryDirectory() as folder, TopicProbe('heartbeat_bench') as probe:
        pins = Path(folder) / 'pins.csv'
        probe.record('/applicator/state', ApplicatorState, STATE_QOS)
        proc = start('applicator_control', 'relay_node', '--ros-args',
                     '-p', f'sim.pin_log:={pins}', '-p', f'hardware_timeout_s:={timeout_s}',
                     '-p', f'state_period_s:={state_period_s}')
        try:
            commands = probe.publisher('/applicator/command', ApplicationCommand, COMMAND_QOS)
            if not probe.wait_for(lambda: commands.get_subscription_count() > 0, 30):
                raise RuntimeError('relay_node never matched')

            def send() -> None:
                now = probe.node.get_clock().now()
                command = ApplicationCommand(apply=True)
                command.header.stamp = now.to_msg()
                command.valid_until = (now + Duration(seconds=LEASE_S)).to_msg()
                commands.publish(command)

            def on() -> bool:
                send()
                states = probe.messages('/applicator/state')
                return bool(states) and states[-1].applicator_on
            if not probe.wait_for(on, 10):
                raise RuntimeError('relay_node never switched ON')
            began = time.monotonic()
            while time.monotonic() < began + seconds:
                send()
                time.sleep(COMMAND_PERIOD_S)
            proc.send_signal(signal.SIGKILL)
            killed = time.monotonic()
            proc.wait(timeout=10)
        finally:
            if proc.poll() is None:
                proc.kill()
            finish(proc)
        samples = parse_pin_log(pins.read_text())
    edges = np.array([t for t in heartbeat_edges(samples) if t >= began])
    gaps = np.diff(edges)
    spreading = [(a, b) for a, b in spreading_intervals(samples, timeout_s, killed + 5.0)
                 if b > began]
    return {
        'edges': len(edges), 'gap_mean_ms': 1e3 * gaps.mean(),
        'gap_p99_ms': 1e3 * np.percentile(gaps, 99), 'gap_max_ms': 1e3 * gaps.max(),
        'interruptions': len(spreading) - 1,
        'off_after_kill_ms': 1e3 * (spreading[-1][1] - killed),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=60.0)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--hardware-timeout', type=float, default=0.25)
    parser.add_argument('--state-period', type=float, default=0.1)
    args = parser.parse_args()
    print(f'state period {args.state_period} s, hardware timeout {args.hardware_timeout} s, '
          f'{args.seconds} s ON per run')
    print('run | edges | gap mean / p99 / max [ms] | interruptions | OFF after kill [ms]')
    for index in range(args.runs):
        r = run(args.seconds, args.hardware_timeout, args.state_period)
        print(f'{index + 1} | {r["edges"]} | {r["gap_mean_ms"]:.1f} / {r["gap_p99_ms"]:.1f} / '
              f'{r["gap_max_ms"]:.1f} | {r["interruptions"]} | {r["off_after_kill_ms"]:.0f}')


if __name__ == '__main__':
    main()

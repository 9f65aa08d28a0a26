"""Benchmark: replay a 10-minute simulated bag through the graph at maximum speed.

    python tests/regression/replay_speed.py [--duration 600] [--lockstep]

Simulates long_dry_drive (with the pavement temperature, as make_bags writes the
regression bags) into a temporary bag, plays it with `play rate_factor:=0
publish_clock:=true` into the friction nodes, controller and relay (tests/regression/
replay.py), and prints, per topic the bag's messages cross, how many were published
and how many each subscriber received, then the speed-up over real time. By default the
processes run with Fast DDS's own resource limits (as on the truck); `--lockstep` gives
them the regression replay's profile instead.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import tempfile

import _workspace  # noqa: F401  (scripts/ and tests/ on sys.path, DDS isolated)
from make_bags import RegressionBag, write_bag
from replay import (
    CLOCK,
    COMPENSATED,
    DIAGNOSTICS,
    ESTIMATE,
    INPUTS,
    PAVEMENT,
    SAMPLES,
    Recording,
    replay,
)

from daq_driver.bag_io import open_bag


def node_health(recording: Recording) -> dict[str, dict[str, int]]:
    """The last health report of each friction node: batches, samples, lost samples."""
    health: dict[str, dict[str, int]] = {}
    for array in recording.messages[DIAGNOSTICS]:
        for status in array.status:
            node = status.name.split(':')[0]
            if status.name.endswith('friction pipeline stage'):
                health[node] = {kv.key: int(kv.value) for kv in status.values
                                if kv.value.isdigit()}
    return health


def clock_ticks(bag: Path) -> int:
    """/clock messages the player publishes: one per distinct timestamp it plays."""
    reader = open_bag(bag)
    try:
        connections = [c for c in reader.connections if c.topic in INPUTS]
        return len({stamp for _, stamp, _ in reader.messages(connections=connections)})
    finally:
        reader.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=600.0, help='s of data')
    parser.add_argument('--lockstep', action='store_true',
                        help='the regression replay\'s Fast DDS profile')
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'long_dry_drive'
        write_bag(RegressionBag(bag.name, 'long_dry_drive', duration_s=args.duration), bag)
        ticks = clock_ticks(bag)
        try:
            recording = replay(bag, lockstep=args.lockstep, count_streams=True,
                               timeout_s=max(600.0, args.duration))
        except RuntimeError as error:  # e.g. the player failing to publish
            print(str(error).splitlines()[0])
            return 1
    received = {topic: len(messages) for topic, messages in recording.messages.items()}
    health = node_health(recording)
    published = recording.published
    rows = [
        # topic, published, {subscriber: received}
        (SAMPLES, published[SAMPLES], {
            'steering_compensation_node': health['steering_compensation_node']['batches'],
            'probe': received[SAMPLES]}),
        (PAVEMENT, published[PAVEMENT], {'probe': received[PAVEMENT]}),
        (COMPENSATED, health['steering_compensation_node']['batches'], {
            'filter_node': health['filter_node']['batches'], 'probe': received[COMPENSATED]}),
        (ESTIMATE, health['filter_node']['batches'], {
            'change_detector_node': health['change_detector_node']['batches'],
            'probe': received[ESTIMATE]}),
        (CLOCK, ticks, {'probe (bag part)': sum(
            1 for t in recording.messages[CLOCK]
            if t.clock.sec + t.clock.nanosec * 1e-9 <= recording.data_s)}),
    ]
    profile = 'lock-step profile' if args.lockstep else 'Fast DDS defaults'
    print(f'{recording.data_s:.0f} s bag at rate_factor 0 with {profile}:')
    print(f'{"topic":34} {"published":>9}  received (lost) per subscriber')
    for topic, sent, by in rows:
        got = ', '.join(f'{name} {n} ({sent - n})' for name, n in by.items())
        print(f'{topic:34} {sent:9d}  {got}')
    lost = {node: h.get('lost_samples', 0) for node, h in health.items()}
    print(f'samples the friction nodes counted as lost (sequence gaps): {lost}')
    print(f'played in {recording.play_wall_s:.1f} s: '
          f'{recording.data_s / recording.play_wall_s:.1f}× real time; the clock ran '
          f'{recording.max_lag_s:.2f} s ahead of the estimates at most')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Rate, continuity and latency of daq_node in sim mode, measured from another process.

    python bench/daq_rate.py [--duration 60] [--batch-size 10]

Starts the installed daq_node on a long simulated drive, subscribes from this process
and prints the sample rate per wall-clock second, sequence gaps and duplicates, and the
latency from a batch's last sample to its arrival here.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time

from friction_msgs.msg import WheelSamples

from _paths import isolate_dds  # also puts scripts/ and tests/ on sys.path
from node_processes import interrupt, start
from topic_probe import TopicProbe

TOPIC = '/friction_wheel/samples'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='s to measure')
    parser.add_argument('--batch-size', type=int, default=10)
    args = parser.parse_args()
    isolate_dds()
    with TopicProbe('daq_rate_probe') as probe:
        probe.record(TOPIC, WheelSamples, qos_profile_sensor_data)
        proc = start('daq_driver', 'daq_node', '--ros-args', '-p', 'sim.scenario:=long_dry_drive',
                     '-p', f'batch_size:={args.batch_size}')
        try:
            probe.wait_for(lambda: len(probe.messages(TOPIC)) > 40, 30)  # warm-up: 1 s
            skip = len(probe.messages(TOPIC))
            probe.wait_for(lambda: False, args.duration)
            # arrival times are monotonic: the ROS clock minus it, read at one instant
            clock_offset = probe.node.get_clock().now().nanoseconds * 1e-9 - time.monotonic()
        finally:
            code, _ = interrupt(proc)
        received = probe.timed_messages(TOPIC)[skip:]
    arrival = np.array([t for t, _ in received])
    counts = np.array([len(m.lateral_force) for _, m in received])
    first = np.array([m.first_sequence for _, m in received])
    stamps = np.array([Time.from_msg(m.header.stamp).nanoseconds * 1e-9 for _, m in received])
    rate = received[0][1].sample_rate
    wall = arrival + clock_offset
    latency_ms = 1e3 * (wall - (stamps + (counts - 1) / rate))
    seconds = np.floor(arrival - arrival[0]).astype(int)
    full = seconds < seconds.max()
    per_second = np.bincount(seconds[full], weights=counts[full])
    steps = np.diff(first)
    print(f'daq_node sim, batches of {args.batch_size} ({1e3 * args.batch_size / rate:.1f} ms)'
          f', {args.duration:.0f} s measured, exit code {code}')
    by_stamp = np.bincount(np.floor(stamps - stamps[0]).astype(int), weights=counts)[:-1]
    print(f'  samples/s over the whole run: {counts[1:].sum() / (arrival[-1] - arrival[0]):.3f}'
          f' (nominal {rate:.0f})')
    print(f'  samples per second of acquisition time: min {by_stamp.min():.0f}, '
          f'max {by_stamp.max():.0f}')
    print(f'  samples per second of arrival time: min {per_second.min():.0f}, '
          f'max {per_second.max():.0f} (arrivals come in whole batches of {args.batch_size})')
    print(f'  sequence gaps: {int(np.count_nonzero(steps > counts[:-1]))}, '
          f'duplicates/reorders: {int(np.count_nonzero(steps < counts[:-1]))}')
    print(f'  latency last sample -> arrival: median {np.median(latency_ms):.2f} ms, '
          f'p99 {np.percentile(latency_ms, 99):.2f} ms, max {latency_ms.max():.2f} ms '
          f'(the first sample of a batch waits a further {1e3 * (args.batch_size - 1) / rate:.1f}'
          f' ms for the batch to fill)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

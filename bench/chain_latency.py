"""Latency the friction node chain adds, measured across processes.

    python bench/chain_latency.py [--duration 60] [--batch-size 10]

This process publishes simulated raw batches on /friction_wheel/samples in real time
and receives /friction/estimate from the installed steering_compensation_node and
filter_node. For each batch it prints, beyond the batch's own duration (which the DAQ
spends filling it), the time from the raw batch leaving here to its estimate
- leaving filter_node: the middleware's source timestamp of the estimate, i.e. what the
  chain adds;
- arriving back here: the middleware's reception timestamp, which adds the last hop.
All three times are on the system clock of this one machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.wheel_simulator import WheelSimulator
from friction_msgs.msg import FrictionEstimate, WheelSamples

from _paths import isolate_dds  # also puts scripts/ and tests/ on sys.path
from node_processes import interrupt, start
from topic_probe import TopicProbe

ESTIMATE = '/friction/estimate'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='s of data')
    parser.add_argument('--batch-size', type=int, default=10)
    args = parser.parse_args()
    isolate_dds()
    simulator = WheelSimulator(load_scenario(resolve_scenario('long_dry_drive')))
    period = args.batch_size / simulator.scenario.sample_rate_hz
    nodes = [start('friction_sensing', name) for name in
             ('steering_compensation_node', 'filter_node')]
    sent: dict[int, int] = {}  # first_sequence -> publish time (system clock, ns)
    # (first_sequence, source, received) of each estimate (system clock, ns)
    timestamps: list[tuple[int, int, int]] = []
    try:
        with TopicProbe('latency_probe') as probe:
            probe.node.create_subscription(
                FrictionEstimate, ESTIMATE,
                lambda msg, info: timestamps.append(
                    (msg.first_sequence, info['source_timestamp'], info['received_timestamp'])),
                QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
            raw = probe.publisher('/friction_wheel/samples', WheelSamples,
                                  qos_profile_sensor_data)
            graph = probe.node
            probe.wait_for(lambda: raw.get_subscription_count() >= 1
                           and graph.count_publishers(ESTIMATE) >= 1, 60)
            probe.wait_for(lambda: False, 1.0)
            sequence, next_send = 0, time.monotonic()
            for _ in range(round(args.duration / period)):
                batch = simulator.next_batch(args.batch_size)
                msg = WheelSamples(
                    first_sequence=sequence, sample_rate=simulator.scenario.sample_rate_hz,
                    lateral_force=batch.lateral_force_n,
                    lateral_acceleration=batch.lateral_accel_mps2,
                    vertical_acceleration=batch.vertical_accel_mps2, speed=batch.speed_mps,
                    flags=bytes(len(batch)))
                msg.header.stamp = graph.get_clock().now().to_msg()
                next_send += period
                time.sleep(max(0.0, next_send - time.monotonic()))
                sent[sequence] = time.time_ns()
                raw.publish(msg)
                sequence += len(batch)
            probe.wait_for(lambda: False, 1.0)
    finally:
        codes = [interrupt(node)[0] for node in nodes]
    latency_ms = 1e-6 * np.array([(source - sent[first], received - sent[first])
                                  for first, source, received in timestamps if first in sent])
    warm = latency_ms[round(2.0 / period):]  # skip the first 2 s (imports, discovery)
    print(f'steering_compensation_node -> filter_node, batches of {args.batch_size} '
          f'({1e3 * period:.1f} ms), {len(warm)} batches after warm-up, exit codes {codes}')
    for column, what in enumerate(('estimate leaves filter_node', 'estimate arrives here')):
        print(f'  raw batch out -> {what}: median {np.median(warm[:, column]):.2f} ms, '
              f'p99 {np.percentile(warm[:, column], 99):.2f} ms, '
              f'max {warm[:, column].max():.2f} ms')
    print(f'  estimates received: {len(latency_ms)} of {len(sent)} batches sent')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Time the simulator: 10 minutes of the long dry drive at 400 Hz (240,000 samples).

Usage: python bench/simulate_speed.py [--duration SECONDS] [--chunk SAMPLES]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.wheel_simulator import WheelSimulator


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=600.0, help="simulated seconds")
    parser.add_argument("--chunk", type=int, default=4000, help="samples per next_batch call")
    args = parser.parse_args(argv)
    scenario = load_scenario(resolve_scenario("long_dry_drive")).with_duration(args.duration)
    sim = WheelSimulator(scenario)
    start = time.perf_counter()
    samples = 0
    while not sim.finished:
        samples += len(sim.next_batch(args.chunk))
    elapsed = time.perf_counter() - start
    print(f"simulated {samples} samples ({args.duration:.0f} s at "
          f"{scenario.sample_rate_hz:.0f} Hz) in {elapsed:.2f} s: "
          f"{samples / elapsed:,.0f} samples/s, {args.duration / elapsed:.0f}x real time")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

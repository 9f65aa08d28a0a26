"""Frames per second that the J1939 decoding layer handles on one core.

Decodes the simulated truck's CCVS1/VDC2 traffic (long_dry_drive) through `J1939Decoder`
and `VehicleBusState`, as the node does for each frame, and again with the frames passing
python-can's virtual bus first (send + recv, unfiltered as the node reads it).
Target: >= 10,000 frames/s.

Usage: python bench/vehicle_bus_decode.py [--frames N] [--repeat R]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

import can

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from daq_driver.j1939_decoding import (
    PGN_CCVS1,
    PGN_VDC2,
    SIGNAL_NAMES,
    J1939Decoder,
)
from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.vehicle_bus_sim import FrameGenerator, TruckProfile
from daq_driver.vehicle_bus_state import VehicleBusState


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--frames', type=int, default=50_000)
    parser.add_argument('--repeat', type=int, default=3, help='best of this many runs')
    args = parser.parse_args(argv)
    decoder = J1939Decoder({PGN_CCVS1: 0x00, PGN_VDC2: 0x0B})
    scenario = load_scenario(resolve_scenario('long_dry_drive'))
    generator = FrameGenerator(TruckProfile.from_scenario(scenario), decoder)
    frames = generator.frames_until(args.frames * 0.01 / 1.1)[:args.frames]

    best = 0.0
    for _ in range(args.repeat):
        state = VehicleBusState(dict.fromkeys(SIGNAL_NAMES, 1.0))
        start = time.perf_counter()
        for i, frame in enumerate(frames):
            state.update(decoder.decode(frame), i * 1e-3)
        best = max(best, len(frames) / (time.perf_counter() - start))
    print(f'decode + state: {len(frames)} frames, best of {args.repeat}: {best:,.0f} frames/s')

    with can.Bus(interface='virtual', channel='bench') as sender, \
            can.Bus(interface='virtual', channel='bench') as bus:
        state = VehicleBusState(dict.fromkeys(SIGNAL_NAMES, 1.0))
        start = time.perf_counter()
        for i, frame in enumerate(frames):
            sender.send(frame)
            state.update(decoder.decode(bus.recv(timeout=1.0)), i * 1e-3)
        rate = len(frames) / (time.perf_counter() - start)
    print(f'virtual bus send + recv + decode + state: {rate:,.0f} frames/s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Write the candump-format log the vehicle-bus tests replay (test/data/vehicle_bus.log).

Two seconds of a truck at a constant 40 km/h turning left at 0.05 rad/s, from the
simulated truck, with faults a real bus shows mixed in at fixed times (listed in FAULTS):
speed not available and in error, a VDC2 from a foreign sender, a short frame, a
reserved raw value, an engine frame of another PGN, and a bus-off followed by a restart.

Usage: python bench/make_vehicle_bus_log.py [OUTPUT]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import can
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from daq_driver.j1939_decoding import (
    CAN_ERR_BUSERROR,
    PGN_CCVS1,
    PGN_VDC2,
    J1939Decoder,
    frame_id,
)
from daq_driver.vehicle_bus_sim import FrameGenerator, TruckProfile

SPEED_KMH = 40.0
YAW_RATE_RPS = 0.05
DURATION_S = 2.0
DEFAULT_OUTPUT = Path(__file__).resolve().parents[1] / 'test' / 'data' / 'vehicle_bus.log'


def _frame(t: float, arbitration_id: int, data: bytes, **kwargs) -> can.Message:
    return can.Message(timestamp=t, arbitration_id=arbitration_id, data=data, **kwargs)


FAULTS = {
    0.505: ('speed not available', lambda: _frame(
        0.505, frame_id(PGN_CCVS1, 0), bytes([0xFF, 0xFF, 0xFF, 0xFF] + [0xFF] * 4))),
    0.705: ('speed error', lambda: _frame(
        0.705, frame_id(PGN_CCVS1, 0), bytes([0xFF, 0x00, 0xFE] + [0xFF] * 5))),
    0.905: ('VDC2 from source address 0x10', lambda: _frame(
        0.905, frame_id(PGN_VDC2, 0x10), bytes(8))),
    1.005: ('CCVS1 of 4 bytes', lambda: _frame(
        1.005, frame_id(PGN_CCVS1, 0), bytes([0xFF, 0x00, 0x28, 0xFF]))),
    1.105: ('yaw rate reserved raw 0xFC00', lambda: _frame(
        1.105, frame_id(PGN_VDC2, 0x0B), bytes([0x00, 0x7D, 0xFF, 0x00, 0xFC, 0x00, 0x7D, 0xFF]))),
    1.205: ('EEC1 (PGN 61444), not read', lambda: _frame(
        1.205, frame_id(61444, 0, priority=3), bytes(8))),
    1.5: ('bus error frame', lambda: _frame(
        1.5, CAN_ERR_BUSERROR, bytes(8), is_extended_id=False, is_error_frame=True)),
}
"""Injected frames: receive time -> (what it is, the frame). A candump log keeps an error
frame only as a bus error (python-can's reader drops its error class), so bus-off is
tested on the virtual bus instead."""

SILENT = (1.5, 1.8)
"""The bus carries nothing after the error frame: every signal goes stale."""


def frames() -> list[can.Message]:
    decoder = J1939Decoder({PGN_CCVS1: 0, PGN_VDC2: 0x0B})
    profile = TruckProfile(np.array([0.0, DURATION_S]), np.full(2, SPEED_KMH / 3.6),
                           np.full(2, YAW_RATE_RPS))
    normal = [f for f in FrameGenerator(profile, decoder).frames_until(DURATION_S)
              if not SILENT[0] <= f.timestamp < SILENT[1]]
    return sorted(normal + [make() for _, make in FAULTS.values()],
                  key=lambda f: f.timestamp)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('output', nargs='?', type=Path, default=DEFAULT_OUTPUT)
    args = parser.parse_args(argv)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    written = frames()
    with can.CanutilsLogWriter(args.output, channel='can0') as writer:
        for frame in written:
            writer.on_message_received(frame)
    print(f'{len(written)} frames -> {args.output}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Fuzz: 20,000 malformed, foreign and out-of-range frames; no crash, no invented value.

Every value the decoder gives is checked against the SPN's bytes decoded here by hand
(little-endian, J1939-71 resolution and offset), never against the DBC it was built from.
"""

from __future__ import annotations

import random

import can

from daq_driver.j1939_decoding import (
    PGN_CCVS1,
    PGN_VDC2,
    FrameKind,
    J1939Decoder,
    SignalStatus,
    frame_id,
)
from daq_driver.vehicle_bus_state import VehicleBusState

FRAMES = 20_000
# PGN -> signal -> (first byte, resolution, offset, SPN range, factor to SI)
SPNS = {
    PGN_CCVS1: {'speed': (1, 1 / 256, 0.0, (0.0, 250.99609375), 1 / 3.6)},
    PGN_VDC2: {'steering_wheel_angle': (0, 1 / 1024, -31.374, (-31.374, 31.374), 1.0),
               'yaw_rate': (3, 1 / 8192, -3.92, (-3.92, 3.92), 1.0),
               'lateral_acceleration': (5, 1 / 2048, -15.687, (-15.687, 15.687), 1.0)},
}
SOURCES = {PGN_CCVS1: 0x00, PGN_VDC2: 0x0B}


def random_frame(rng: random.Random) -> can.Message:
    kind = rng.random()
    length = rng.choice([8] * 6 + list(range(8)) + [12, 64])
    data = bytes(rng.getrandbits(8) for _ in range(length))
    if kind < 0.05:                                           # error frames of any class
        return can.Message(arbitration_id=rng.getrandbits(11), is_extended_id=False,
                           is_error_frame=True, data=data[:8])
    if kind < 0.10:                                           # 11-bit and remote frames
        return can.Message(arbitration_id=rng.getrandbits(11), is_extended_id=False,
                           data=data[:8], is_remote_frame=rng.random() < 0.5)
    if kind < 0.25:                                           # any 29-bit id
        return can.Message(arbitration_id=rng.getrandbits(29), data=data,
                           is_fd=length > 8)
    pgn = rng.choice(list(SPNS))
    source = SOURCES[pgn] if rng.random() < 0.8 else rng.getrandbits(8)
    if length == 8 and rng.random() < 0.5:                    # values near the range edges
        data = bytearray(data)
        for first, *_ in SPNS[pgn].values():
            raw = rng.choice([0xFAFF, 0xFB00, 0xFDFF, 0xFE00, 0xFEFF, 0xFF00, 0xFFFF,
                              rng.randrange(0xFA00, 0x10000), 0, rng.getrandbits(16)])
            data[first:first + 2] = raw.to_bytes(2, 'little')
        data = bytes(data)
    return can.Message(arbitration_id=frame_id(pgn, source, rng.randrange(8)), data=data,
                       is_fd=length > 8, dlc=length)


def expected(pgn: int, name: str, data: bytes) -> tuple[SignalStatus, float | None]:
    first, resolution, offset, (low, high), to_si = SPNS[pgn][name]
    raw = int.from_bytes(data[first:first + 2], 'little')
    if raw >= 0xFF00:
        return SignalStatus.NOT_AVAILABLE, None
    if raw >= 0xFE00:
        return SignalStatus.ERROR, None
    if raw > 0xFAFF:
        return SignalStatus.OUT_OF_RANGE, None
    value = raw * resolution + offset
    if not low <= value <= high:
        return SignalStatus.OUT_OF_RANGE, None
    return SignalStatus.OK, value * to_si


def test_fuzzed_frames_never_crash_and_never_invent_a_value() -> None:
    rng = random.Random(16)
    decoder = J1939Decoder(SOURCES)
    state = VehicleBusState({name: 1.0 for spns in SPNS.values() for name in spns})
    kinds: dict[FrameKind, int] = {}
    published: set[float] = set()
    faulty = 0                                   # frames refused or with a signal not OK
    for i in range(FRAMES):
        msg = random_frame(rng)
        result = decoder.decode(msg)
        kinds[result.kind] = kinds.get(result.kind, 0) + 1
        state.update(result, i * 1e-3)
        if result.kind is not FrameKind.DECODED:
            assert result.signals == {}
            faulty += result.kind is not FrameKind.IGNORED or msg.is_error_frame \
                or len(msg.data) != 8
            continue
        faulty += any(s.status is not SignalStatus.OK for s in result.signals.values())
        assert len(msg.data) == 8 and not msg.is_error_frame and msg.is_extended_id
        assert result.source_address == SOURCES[result.pgn]
        for name, signal in result.signals.items():
            status, value = expected(result.pgn, name, bytes(msg.data))
            assert signal.status is status, (name, msg)
            if value is None:
                assert signal.value is None
            else:
                assert abs(signal.value - value) < 1e-9
                published.add(signal.value)
        for name in result.signals:
            reading = state.reading(name, i * 1e-3)
            assert reading.value is None or reading.value in published
    assert sum(kinds.values()) == FRAMES
    assert all(kinds.get(kind, 0) >= 100 for kind in FrameKind), kinds
    assert faulty >= 10_000

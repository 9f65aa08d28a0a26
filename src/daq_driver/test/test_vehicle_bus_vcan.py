"""The decoder on a real SocketCAN interface (vcan), where the kernel offers one."""

from __future__ import annotations

from collections.abc import Iterator
import shutil
import subprocess

import can
import pytest

from daq_driver.j1939_decoding import (
    PGN_CCVS1,
    PGN_VDC2,
    FrameKind,
    J1939Decoder,
    can_filters,
    frame_id,
)

INTERFACE = 'vcan_j1939t'


def _ip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(['ip', 'link', *args], capture_output=True, text=True, check=False)


@pytest.fixture
def vcan() -> Iterator[str]:
    """A vcan interface of the test's own, removed afterwards; skips where there is none."""
    if shutil.which('ip') is None:
        pytest.skip('no ip command (iproute2) to create a vcan interface')
    added = _ip('add', 'dev', INTERFACE, 'type', 'vcan')
    if added.returncode != 0:
        pytest.skip(f'this kernel offers no vcan interface: {added.stderr.strip()}')
    try:
        up = _ip('set', 'up', INTERFACE)
        if up.returncode != 0:
            pytest.skip(f'cannot bring {INTERFACE} up: {up.stderr.strip()}')
        yield INTERFACE
    finally:
        _ip('delete', INTERFACE)


def test_speed_over_socketcan(vcan: str) -> None:
    decoder = J1939Decoder({PGN_CCVS1: 0x00, PGN_VDC2: 0x0B})
    with can.Bus(interface='socketcan', channel=vcan, can_filters=can_filters()) as receiver, \
            can.Bus(interface='socketcan', channel=vcan) as sender:
        sender.send(can.Message(arbitration_id=0x0CF00400, data=bytes(8)))   # filtered out
        sender.send(can.Message(arbitration_id=frame_id(PGN_CCVS1, 0),
                                data=bytes([0xFF, 0x00, 0x32] + [0xFF] * 5)))
        msg = receiver.recv(timeout=2.0)
        assert msg is not None
        result = decoder.decode(msg)
        assert result.kind is FrameKind.DECODED
        assert result.signals['speed'].value == pytest.approx(50.0 / 3.6)
        assert receiver.recv(timeout=0.1) is None

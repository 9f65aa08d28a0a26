"""J1939 decoding over python-can's virtual bus: scaling, J1939-71 ranges, refused frames."""

from __future__ import annotations

from collections.abc import Iterator
import math

import can
import numpy as np
import pytest

from daq_driver.j1939_decoding import (
    CAN_ERR_BUSOFF,
    CAN_ERR_RESTARTED,
    PGN_CCVS1,
    PGN_VDC2,
    FrameKind,
    J1939Decoder,
    SignalStatus,
    can_filters,
    classify_raw,
    frame_id,
    pgn_of,
)
from daq_driver.vehicle_bus_sim import FrameGenerator, TruckProfile, steering_wheel_angle
from daq_driver.vehicle_bus_state import BUS_OFF, NO_DATA, STALE, VehicleBusState

CCVS1_ID = frame_id(PGN_CCVS1, 0x00)
VDC2_ID = frame_id(PGN_VDC2, 0x0B)


@pytest.fixture
def decoder() -> J1939Decoder:
    return J1939Decoder({PGN_CCVS1: 0x00, PGN_VDC2: 0x0B})


@pytest.fixture
def buses() -> Iterator[tuple[can.BusABC, can.BusABC]]:
    """A sender and a receiver on one virtual channel."""
    sender = can.Bus(interface='virtual', channel='j1939_test')
    receiver = can.Bus(interface='virtual', channel='j1939_test')
    yield sender, receiver
    sender.shutdown()
    receiver.shutdown()


def through(buses, *frames: can.Message) -> list[can.Message]:
    sender, receiver = buses
    for frame in frames:
        sender.send(frame)
    received = []
    while (msg := receiver.recv(timeout=0.05)) is not None:
        received.append(msg)
    return received


def ccvs1(raw_speed: int, source: int = 0x00) -> can.Message:
    data = bytes([0xFF, raw_speed & 0xFF, raw_speed >> 8, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])
    return can.Message(arbitration_id=frame_id(PGN_CCVS1, source), data=data)


def vdc2(steer: int, yaw: int, lateral: int) -> can.Message:
    data = bytes([steer & 0xFF, steer >> 8, 0xFF, yaw & 0xFF, yaw >> 8,
                  lateral & 0xFF, lateral >> 8, 0xFF])
    return can.Message(arbitration_id=VDC2_ID, data=data)


def test_frame_ids_and_pgns() -> None:
    assert CCVS1_ID == 0x18FEF100 and VDC2_ID == 0x18F0090B
    assert pgn_of(0x0CF00400) == 61444                       # EEC1, PDU2
    assert pgn_of(0x0C000F3D) == 0                           # TSC1 to 0x0F: PDU1 clears PS


def test_speed_scaling_through_the_virtual_bus(decoder, buses) -> None:
    (msg,) = through(buses, ccvs1(12800))                    # 12800 / 256 = 50 km/h
    result = decoder.decode(msg)
    assert result.kind is FrameKind.DECODED and result.source_address == 0
    speed = result.signals['speed']
    assert speed.status is SignalStatus.OK and speed.value == pytest.approx(50.0 / 3.6)


def test_vdc2_scaling_and_signs(decoder, buses) -> None:
    # raw = (value - offset) / resolution: +1 rad, -0.5 rad/s, +2 m/s^2 (to the left)
    steer = round((1.0 + 31.374) * 1024)
    yaw = round((-0.5 + 3.92) * 8192)
    lateral = round((2.0 + 15.687) * 2048)
    (msg,) = through(buses, vdc2(steer, yaw, lateral))
    signals = decoder.decode(msg).signals
    assert signals['steering_wheel_angle'].value == pytest.approx(1.0, abs=1 / 1024)
    assert signals['yaw_rate'].value == pytest.approx(-0.5, abs=1 / 8192)
    assert signals['lateral_acceleration'].value == pytest.approx(2.0, abs=1 / 2048)


@pytest.mark.parametrize(('raw', 'status'), [
    (0x0000, SignalStatus.OK), (0xFAFF, SignalStatus.OK),
    (0xFB00, SignalStatus.OUT_OF_RANGE), (0xFDFF, SignalStatus.OUT_OF_RANGE),
    (0xFE00, SignalStatus.ERROR), (0xFEFF, SignalStatus.ERROR),
    (0xFF00, SignalStatus.NOT_AVAILABLE), (0xFFFF, SignalStatus.NOT_AVAILABLE),
])
def test_j1939_71_ranges_of_the_speed(decoder, raw, status) -> None:
    speed = decoder.decode(ccvs1(raw)).signals['speed']
    assert speed.status is status and speed.raw == raw
    assert (speed.value is not None) == (status is SignalStatus.OK)


def test_one_byte_ranges() -> None:
    assert [classify_raw(r, 8) for r in (250, 251, 253, 254, 255)] == [
        None, SignalStatus.OUT_OF_RANGE, SignalStatus.OUT_OF_RANGE, SignalStatus.ERROR,
        SignalStatus.NOT_AVAILABLE]


def test_valid_raw_beyond_the_spn_range_is_out_of_range(decoder) -> None:
    # 0xFAFF of the steering angle scales to 31.3750 rad, beyond the SPN's 31.374 rad
    steer = decoder.decode(vdc2(0xFAFF, 0x7D00, 0x7D00)).signals['steering_wheel_angle']
    assert steer.status is SignalStatus.OUT_OF_RANGE and steer.value is None


def test_refused_and_ignored_frames(decoder, buses) -> None:
    frames = [
        ccvs1(12800, source=0x17),                                      # cluster, not engine
        can.Message(arbitration_id=CCVS1_ID, data=bytes(4)),            # 4 bytes
        can.Message(arbitration_id=0x123, data=bytes(8), is_extended_id=False),
        can.Message(arbitration_id=CCVS1_ID, is_remote_frame=True, dlc=8),
    ]
    kinds = [decoder.decode(m).kind for m in frames]
    assert kinds == [FrameKind.UNKNOWN_SOURCE, FrameKind.WRONG_LENGTH, FrameKind.IGNORED,
                     FrameKind.IGNORED]
    assert all(decoder.decode(m).signals == {} for m in frames)


def test_filters_pass_our_pgns_from_any_sender() -> None:
    with can.Bus(interface='virtual', channel='filter_test') as sender, \
            can.Bus(interface='virtual', channel='filter_test',
                    can_filters=can_filters()) as receiver:
        sent = [ccvs1(1, source=0x17), can.Message(arbitration_id=0x0CF00400, data=bytes(8)),
                vdc2(0, 0, 0), can.Message(arbitration_id=frame_id(65266, 0), data=bytes(8))]
        received = through((sender, receiver), *sent)
    assert [m.arbitration_id for m in received] == [0x18FEF117, VDC2_ID]


def test_error_frames_flag_bus_off_and_restart(decoder, buses) -> None:
    off = can.Message(arbitration_id=CAN_ERR_BUSOFF, is_error_frame=True,
                      is_extended_id=False, data=bytes(8))
    restart = can.Message(arbitration_id=CAN_ERR_RESTARTED, is_error_frame=True,
                          is_extended_id=False, data=bytes(8))
    results = [decoder.decode(m) for m in through(buses, off, restart)]
    assert [(r.kind, r.bus_off, r.restarted) for r in results] == [
        (FrameKind.BUS_ERROR, True, False), (FrameKind.BUS_ERROR, False, True)]


def test_state_timeouts_bus_off_and_recovery(decoder) -> None:
    state = VehicleBusState({'speed': 0.3, 'yaw_rate': 0.1})
    assert state.reading('speed', 0.0).state == NO_DATA
    state.update(decoder.decode(ccvs1(12800)), 10.0)
    assert state.reading('speed', 10.25).value == pytest.approx(50 / 3.6)
    stale = state.reading('speed', 10.31)
    assert stale.state == STALE and stale.value is None and stale.age_s == pytest.approx(0.31)
    state.update(decoder.decode(ccvs1(0xFF00)), 10.4)
    assert state.reading('speed', 10.4).state == 'not available'
    state.update(decoder.decode(ccvs1(12800)), 10.5)
    state.update(decoder.decode(can.Message(arbitration_id=CAN_ERR_BUSOFF,
                                            is_error_frame=True)), 10.51)
    assert state.bus_off and state.reading('speed', 10.52).state == BUS_OFF
    state.update(decoder.decode(ccvs1(6400)), 10.6)        # frames again: bus-off is over
    assert not state.bus_off and state.reading('speed', 10.6).value == pytest.approx(25 / 3.6)
    assert state.reading('yaw_rate', 10.6).state == NO_DATA
    assert state.frames[FrameKind.DECODED] == 4 and state.bus_off_count == 1
    with pytest.raises(ValueError, match='timeout'):
        VehicleBusState({'speed': 0.0})


def test_bad_source_addresses_are_refused() -> None:
    with pytest.raises(ValueError, match=r'not 0\.\.253'):
        J1939Decoder({PGN_CCVS1: 255, PGN_VDC2: 0x0B})
    with pytest.raises(ValueError, match='no source address'):
        J1939Decoder({PGN_CCVS1: 0})


def test_simulated_truck_round_trips_through_the_bus(decoder, buses) -> None:
    times = np.array([0.0, 1.0])
    profile = TruckProfile(times, np.array([5.0, 15.0]), np.array([0.1, -0.2]))
    generator = FrameGenerator(profile, decoder, wheelbase_m=5.0, steering_ratio=20.0)
    frames = generator.frames_until(0.5)
    assert [f.arbitration_id for f in frames].count(CCVS1_ID) == 6      # 0, 0.1 .. 0.5 s
    assert [f.arbitration_id for f in frames].count(VDC2_ID) == 51
    assert all(f.data[7] == 0xFF for f in frames)                       # unused bits at 1
    received = through(buses, *frames)          # the virtual bus stamps the send time
    assert len(received) == len(frames)
    for sent, msg in zip(frames, received, strict=True):
        speed, yaw = profile.at(sent.timestamp)
        signals = decoder.decode(msg).signals
        if msg.arbitration_id == CCVS1_ID:
            assert signals['speed'].value == pytest.approx(speed, abs=0.5 / 256 / 3.6)
        else:
            assert signals['yaw_rate'].value == pytest.approx(yaw, abs=0.5 / 8192 + 1e-9)
            assert signals['lateral_acceleration'].value == pytest.approx(
                speed * yaw, abs=0.5 / 2048 + 1e-9)
            assert signals['steering_wheel_angle'].value == pytest.approx(
                steering_wheel_angle(speed, yaw, 5.0, 20.0), abs=0.5 / 1024 + 1e-9)
    assert not generator.finished
    generator.frames_until(2.0)
    assert generator.finished
    assert math.isclose(steering_wheel_angle(10.0, 0.1, 5.0, 20.0), 20 * math.atan(0.05))

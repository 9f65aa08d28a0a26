"""A candump-format log (test/data/vehicle_bus.log) replayed through the decoder and state.

The log is written by bench/make_vehicle_bus_log.py: a truck at 40 km/h turning left at
0.05 rad/s, with the faults listed in its FAULTS at known times, then 0.3 s of silence
after a bus error at 1.5 s.
"""

from __future__ import annotations

from pathlib import Path

import can
import pytest

from daq_driver.j1939_decoding import PGN_CCVS1, PGN_VDC2, FrameKind, J1939Decoder
from daq_driver.vehicle_bus_state import STALE, Reading, VehicleBusState

LOG = Path(__file__).parent / 'data' / 'vehicle_bus.log'
TIMEOUTS = {'speed': 0.3, 'yaw_rate': 0.1, 'steering_wheel_angle': 0.1,
            'lateral_acceleration': 0.1}


def replay(until_s: float = float('inf')
           ) -> tuple[list[tuple[float, FrameKind, dict[str, Reading]]], VehicleBusState]:
    """(log time, frame kind, readings just after it) of each frame up to `until_s`, and
    the state then."""
    decoder = J1939Decoder({PGN_CCVS1: 0x00, PGN_VDC2: 0x0B})
    state = VehicleBusState(TIMEOUTS)
    seen = []
    for msg in can.LogReader(LOG):
        if msg.timestamp > until_s:
            break
        result = decoder.decode(msg)
        state.update(result, msg.timestamp)
        seen.append((msg.timestamp, result.kind, {
            name: state.reading(name, msg.timestamp) for name in TIMEOUTS}))
    return seen, state


def test_every_frame_is_accounted_for() -> None:
    seen, state = replay()
    assert len(seen) == 196
    # 189 regular frames and 3 with bad values decode; the other four are refused
    assert state.frames == {FrameKind.DECODED: 192, FrameKind.UNKNOWN_SOURCE: 1,
                            FrameKind.WRONG_LENGTH: 1, FrameKind.IGNORED: 1,
                            FrameKind.BUS_ERROR: 1}


def test_values_are_the_recorded_ones_and_faults_never_become_numbers() -> None:
    seen, state = replay()
    for name, sent, resolution in (('speed', 40.0 / 3.6, 1 / 256 / 3.6),
                                   ('yaw_rate', 0.05, 1 / 8192)):
        values = [r[name].value for _, _, r in seen if r[name].state == 'ok']
        assert len(values) > 20
        assert all(v == pytest.approx(sent, abs=resolution / 2) for v in values)
        assert all(r[name].value is None for _, _, r in seen if r[name].state != 'ok')
    at = {round(t, 3): r for t, _, r in seen}
    assert at[0.505]['speed'].state == 'not available' and at[0.505]['speed'].value is None
    assert at[0.705]['speed'].state == 'error'
    assert at[0.905]['yaw_rate'].state == 'ok'            # the foreign VDC2 changed nothing
    assert at[1.105]['yaw_rate'].state == 'out of range'
    assert at[1.105]['lateral_acceleration'].state == 'ok'
    bad_speeds = sum(n for (name, status), n in state.signal_statuses.items()
                     if name == 'speed' and status.value != 'ok')
    assert bad_speeds == 2


def test_silence_after_the_bus_error_makes_every_signal_stale() -> None:
    seen, state = replay(until_s=1.5)
    assert seen[-1][1] is FrameKind.BUS_ERROR
    assert all(r.state == 'ok' for r in seen[-2][2].values())
    for name, timeout in TIMEOUTS.items():
        last = 1.5 - state.reading(name, 1.5).age_s      # 1.4 s (CCVS1) or 1.49 s (VDC2)
        assert last == pytest.approx(1.4 if name == 'speed' else 1.49)
        assert state.reading(name, last + timeout * 0.99).state == 'ok'
        reading = state.reading(name, last + timeout * 1.01)
        assert (reading.state, reading.value) == (STALE, None), name
    _, state = replay(until_s=1.8)                        # traffic again
    assert all(state.reading(name, 1.8).state == 'ok' for name in TIMEOUTS)

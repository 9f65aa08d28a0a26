"""J1939 frames -> vehicle signals, with the SAE J1939-71 validity ranges (no rclpy).

The frames are decoded with cantools from the DBC shipped in the package (CCVS1 PGN 65265:
wheel-based vehicle speed; VDC2 PGN 61449: steering wheel angle, yaw rate, lateral
acceleration). A raw value is only turned into a number when it lies in the J1939 valid
range and the scaled value in the DBC's operating range; otherwise the signal carries a
status (not available, error, out of range) and no value. A frame is refused whole when
its length is wrong or its sender is not the configured source address; error frames
are reported as bus errors (bus-off separately). Signs follow ISO 8855 and REP-103:
steering, yaw and lateral acceleration are positive to the left.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import can
import cantools
from cantools.database.can import Message as DbcMessage

DBC_PATH = Path(__file__).with_name('j1939_vehicle.dbc')

PGN_CCVS1 = 65265
PGN_VDC2 = 61449
J1939_DATA_LENGTH = 8

CAN_ERR_BUSOFF = 0x40
"""Error class bit of a SocketCAN error frame's id (linux/can/error.h): bus off."""
CAN_ERR_BUSERROR = 0x80
"""Error class bit: a bus error (what a candump log keeps of any error frame)."""
CAN_ERR_RESTARTED = 0x100
"""Error class bit: the controller restarted after bus-off."""


class SignalStatus(Enum):
    """What a received raw value means (SAE J1939-71 §5.1.4 ranges)."""

    OK = 'ok'
    NOT_AVAILABLE = 'not available'
    ERROR = 'error'
    OUT_OF_RANGE = 'out of range'    # reserved / parameter-specific raw, or beyond the DBC range


class FrameKind(Enum):
    """What a received CAN frame was."""

    DECODED = 'decoded'
    IGNORED = 'ignored'              # not one of our PGNs, a remote or an 11-bit frame
    WRONG_LENGTH = 'wrong length'
    UNKNOWN_SOURCE = 'unknown source'
    BUS_ERROR = 'bus error'          # an error frame


@dataclass(frozen=True)
class SignalValue:
    """One decoded signal in SI units; `value` is None unless `status` is OK."""

    value: float | None
    status: SignalStatus
    raw: int


@dataclass(frozen=True)
class FrameResult:
    """The outcome of one frame; `signals` is filled for DECODED frames only."""

    kind: FrameKind
    pgn: int | None = None
    source_address: int | None = None
    signals: Mapping[str, SignalValue] = field(default_factory=dict)
    bus_off: bool = False
    restarted: bool = False


@dataclass(frozen=True)
class _SignalSpec:
    name: str          # our name
    dbc_name: str
    to_si: float       # factor from the DBC unit to SI


SIGNALS: dict[int, tuple[_SignalSpec, ...]] = {
    PGN_CCVS1: (_SignalSpec('speed', 'WheelBasedVehicleSpeed', 1.0 / 3.6),),  # km/h -> m/s
    PGN_VDC2: (
        _SignalSpec('steering_wheel_angle', 'SteeringWheelAngle', 1.0),        # rad
        _SignalSpec('yaw_rate', 'YawRate', 1.0),                              # rad/s
        _SignalSpec('lateral_acceleration', 'LateralAcceleration', 1.0),      # m/s^2
    ),
}
"""The signals read from each PGN."""

SIGNAL_NAMES = tuple(s.name for specs in SIGNALS.values() for s in specs)


def pgn_of(arbitration_id: int) -> int:
    """The parameter group number of a 29-bit J1939 id (PDU1: destination cleared)."""
    pgn = (arbitration_id >> 8) & 0x3FFFF
    if (pgn >> 8) & 0xFF < 240:
        pgn &= 0x3FF00
    return pgn


def source_address_of(arbitration_id: int) -> int:
    return arbitration_id & 0xFF


def frame_id(pgn: int, source_address: int, priority: int = 6) -> int:
    """The 29-bit id of a PDU2 (broadcast) PGN sent by `source_address`."""
    return (priority << 26) | (pgn << 8) | source_address


def classify_raw(raw: int, length_bits: int) -> SignalStatus | None:
    """J1939-71 meaning of a raw value outside the valid range (None: in range).

    1 byte: 0..250 valid, 251..253 reserved/indicator, 254 error, 255 not available;
    2 bytes: 0..0xFAFF valid, ..0xFDFF reserved/indicator, 0xFExx error, 0xFFxx n/a.
    """
    top = raw >> (length_bits - 8)
    if top == 0xFF:
        return SignalStatus.NOT_AVAILABLE
    if top == 0xFE:
        return SignalStatus.ERROR
    if top > 0xFA or (length_bits == 8 and raw > 250):
        return SignalStatus.OUT_OF_RANGE
    return None


def can_filters(pgns: tuple[int, ...] = tuple(SIGNALS)) -> list[dict]:
    """python-can filters passing our (PDU2) PGNs from any source: for SocketCAN, whose
    kernel filters spare the process every other frame and still deliver error frames."""
    return [{'can_id': pgn << 8, 'can_mask': 0x3FFFF00, 'extended': True} for pgn in pgns]


class J1939Decoder:
    """Decodes CCVS1 and VDC2 frames from the configured source addresses."""

    def __init__(self, source_addresses: Mapping[int, int],
                 dbc_path: Path | str = DBC_PATH) -> None:
        """`source_addresses`: the one accepted sender of each PGN of SIGNALS."""
        missing = set(SIGNALS) - set(source_addresses)
        if missing:
            raise ValueError(f'no source address for PGN(s) {sorted(missing)}')
        for pgn, address in source_addresses.items():
            if not 0 <= address <= 253:   # 254 is the null address, 255 global
                raise ValueError(f'PGN {pgn}: source address {address} is not 0..253')
        self.source_addresses = dict(source_addresses)
        database = cantools.database.load_file(str(dbc_path))
        by_pgn: dict[int, DbcMessage] = {pgn_of(m.frame_id): m for m in database.messages}
        self._messages = {pgn: by_pgn[pgn] for pgn in SIGNALS}
        self._specs = {
            pgn: tuple((spec, self._messages[pgn].get_signal_by_name(spec.dbc_name))
                       for spec in specs)
            for pgn, specs in SIGNALS.items()}

    def dbc_message(self, pgn: int) -> DbcMessage:
        return self._messages[pgn]

    def decode(self, msg: can.Message) -> FrameResult:
        """The meaning of one received frame; never raises on its content."""
        if msg.is_error_frame:
            error_class = msg.arbitration_id
            return FrameResult(FrameKind.BUS_ERROR, bus_off=bool(error_class & CAN_ERR_BUSOFF),
                               restarted=bool(error_class & CAN_ERR_RESTARTED))
        if not msg.is_extended_id or msg.is_remote_frame:
            return FrameResult(FrameKind.IGNORED)
        pgn = pgn_of(msg.arbitration_id)
        source = source_address_of(msg.arbitration_id)
        specs = self._specs.get(pgn)
        if specs is None:
            return FrameResult(FrameKind.IGNORED, pgn, source)
        if source != self.source_addresses[pgn]:
            return FrameResult(FrameKind.UNKNOWN_SOURCE, pgn, source)
        data = bytes(msg.data)
        if len(data) != J1939_DATA_LENGTH or msg.dlc != J1939_DATA_LENGTH:
            return FrameResult(FrameKind.WRONG_LENGTH, pgn, source)
        raws = self._messages[pgn].decode(data, decode_choices=False, scaling=False)
        signals = {spec.name: self._signal(spec, dbc, int(raws[spec.dbc_name]))
                   for spec, dbc in specs}
        return FrameResult(FrameKind.DECODED, pgn, source, signals)

    @staticmethod
    def _signal(spec: _SignalSpec, dbc, raw: int) -> SignalValue:
        status = classify_raw(raw, dbc.length)
        if status is not None:
            return SignalValue(None, status, raw)
        scaled = dbc.conversion.raw_to_scaled(raw, decode_choices=False)
        if not dbc.minimum <= scaled <= dbc.maximum:
            return SignalValue(None, SignalStatus.OUT_OF_RANGE, raw)
        return SignalValue(scaled * spec.to_si, SignalStatus.OK, raw)

"""The RoadWatch frame ``$AAAAPPPP*CC\\r\\n`` (report §3.1): its fields, encoder and decoder.

The report gives no format; this package defines one (README): each temperature is 4 hex
digits, 16-bit two's complement, 0.1 °F per count; ``CC`` is the XOR of the 8 payload
characters. Temperatures leave this module in °C (REP-103).
"""

from dataclasses import dataclass, fields
from functools import reduce
import math
from operator import xor
from typing import NamedTuple

from snowplow_runtime.units import celsius_to_fahrenheit, fahrenheit_to_celsius

from .errors import ConfigError, EncodeError


class Field(NamedTuple):
    """A payload field: hex digits (two's complement), °F per count, valid range in °F."""

    name: str
    digits: int
    scale_f: float
    min_f: float
    max_f: float


FIELDS = (
    Field('air_temperature', 4, 0.1, -60.0, 140.0),
    Field('pavement_temperature', 4, 0.1, -60.0, 180.0),
)
START, SEPARATOR, TERMINATOR = b'$', b'*', b'\r\n'
HEX_DIGITS = b'0123456789abcdefABCDEF'
PAYLOAD_LENGTH = sum(field.digits for field in FIELDS)
BODY_LENGTH = PAYLOAD_LENGTH + len(SEPARATOR) + 2
FRAME_LENGTH = len(START) + BODY_LENGTH + len(TERMINATOR)


def checksum(payload: bytes) -> int:
    """XOR of the payload's ASCII characters."""
    return reduce(xor, payload, 0)


def encode_counts(air_counts: int, pavement_counts: int) -> bytes:
    """The frame carrying these counts (upper-case hex); raises EncodeError if they don't fit."""
    digits = []
    for field, counts in zip(FIELDS, (air_counts, pavement_counts), strict=True):
        half = 1 << (4 * field.digits - 1)
        if not -half <= counts < half:
            raise EncodeError(f'{field.name}: counts {counts} outside {-half}..{half - 1}')
        digits.append(f'{counts & (2 * half - 1):0{field.digits}X}')
    payload = ''.join(digits).encode('ascii')
    return START + payload + SEPARATOR + f'{checksum(payload):02X}'.encode() + TERMINATOR


def encode(air_temperature_c: float, pavement_temperature_c: float) -> bytes:
    """The frame for two temperatures in °C, each rounded to the nearest count."""
    counts = []
    for field, value_c in zip(FIELDS, (air_temperature_c, pavement_temperature_c),
                              strict=True):
        if not math.isfinite(value_c):
            raise EncodeError(f'{field.name}: cannot encode the non-finite value {value_c}')
        counts.append(round(celsius_to_fahrenheit(value_c) / field.scale_f))
    return encode_counts(*counts)


@dataclass(frozen=True)
class Reading:
    """One decoded frame; temperatures in °C, ``receive_time_s`` as passed to ``feed``."""

    air_temperature_c: float
    pavement_temperature_c: float
    receive_time_s: float


@dataclass
class DecoderCounters:
    """Frames accepted, and rejected by reason (README); ``discarded_bytes`` counts bytes."""

    frames_ok: int = 0
    bad_checksum: int = 0
    truncated: int = 0
    non_hex: int = 0
    bad_length: int = 0
    bad_separator: int = 0
    out_of_range: int = 0
    overflow: int = 0
    discarded_bytes: int = 0

    @property
    def frames_rejected(self) -> int:
        """Sum of the frame error counters."""
        return sum(getattr(self, f.name) for f in fields(self)
                   if f.name not in ('frames_ok', 'discarded_bytes'))


class FrameDecoder:
    """Streaming decoder: the result depends on the byte stream only, not on its chunks.

    A frame is looked for within ``max_frame_bytes`` of its start marker and decided once
    that window is complete or holds a terminator or another start marker.
    """

    def __init__(self, max_frame_bytes: int = 2 * FRAME_LENGTH) -> None:
        if isinstance(max_frame_bytes, bool) or not isinstance(max_frame_bytes, int) \
                or max_frame_bytes < FRAME_LENGTH:
            raise ConfigError(f'max_frame_bytes must be an integer >= the frame length '
                              f'{FRAME_LENGTH}, got {max_frame_bytes!r}')
        self.max_frame_bytes = max_frame_bytes
        self.counters = DecoderCounters()
        self._buffer = bytearray()

    @property
    def buffered_bytes(self) -> int:
        """Bytes held while waiting for the rest of a frame (at most ``max_frame_bytes``)."""
        return len(self._buffer)

    def feed(self, data: bytes, receive_time_s: float) -> list[Reading]:
        """Readings completed by ``data``, stamped ``receive_time_s``; never raises."""
        buffer = self._buffer
        buffer += data
        readings: list[Reading] = []
        position = 0
        while True:
            start = buffer.find(START, position)
            if start < 0:
                self.counters.discarded_bytes += len(buffer) - position
                position = len(buffer)
                break
            self.counters.discarded_bytes += start - position
            window_end = start + self.max_frame_bytes
            end = buffer.find(TERMINATOR, start + 1, window_end)
            next_start = buffer.find(START, start + 1, window_end if end < 0 else end)
            if next_start >= 0:
                self.counters.truncated += 1
                position = next_start
            elif end >= 0:
                self._decode_body(bytes(buffer[start + 1:end]), receive_time_s, readings)
                position = end + len(TERMINATOR)
            elif len(buffer) >= window_end:
                self.counters.overflow += 1
                position = start + 1
            else:
                position = start
                break
        del buffer[:position]
        return readings

    def _decode_body(self, body: bytes, stamp: float, readings: list[Reading]) -> None:
        counters = self.counters
        if len(body) != BODY_LENGTH:
            counters.bad_length += 1
            return
        payload, separator, sent = (body[:PAYLOAD_LENGTH], body[PAYLOAD_LENGTH:-2],
                                    body[-2:])
        if separator != SEPARATOR:
            counters.bad_separator += 1
        elif (payload + sent).translate(None, HEX_DIGITS):
            counters.non_hex += 1
        elif int(sent, 16) != checksum(payload):
            counters.bad_checksum += 1
        else:
            values_c = []
            position = 0
            for field in FIELDS:
                raw = int(payload[position:position + field.digits], 16)
                position += field.digits
                bits = 4 * field.digits
                value_f = (raw - (raw >> (bits - 1) << bits)) * field.scale_f
                if not field.min_f <= value_f <= field.max_f:
                    counters.out_of_range += 1
                    return
                values_c.append(fahrenheit_to_celsius(value_f))
            counters.frames_ok += 1
            readings.append(Reading(*values_c, stamp))

"""Frame encoder (inverse of ``frame_decoder``) and frame corruption helpers (report §3.1).

Used by the RoadWatch simulator and the tests. Values follow the decoder's convention:
temperatures in °C, non-temperature fields in their own unit. ``corrupt_frame`` applies
faults that a layout with a checksum always rejects (one bit flip, truncation, non-hex
digit) or rejects except with negligible probability (marker-free garbage inserted inside
the frame), so tests can demand that no corrupted frame decodes to a value never sent.
"""

from collections.abc import Callable, Mapping
import math
import random

from .checksum import compute_checksum
from .errors import EncodeError
from .frame_layout import (
    AIR_TEMPERATURE,
    CHECKSUM_SUFFIX,
    DEFAULT_LAYOUT,
    HEX_DIGIT_BYTES,
    PAVEMENT_TEMPERATURE,
    FieldSpec,
    FrameLayout,
)
from .temperature_units import from_celsius

#: Printable characters that are never hex digits; framing characters are removed per layout.
_NON_HEX_CANDIDATES = bytes(
    byte for byte in range(0x21, 0x7F) if byte not in HEX_DIGIT_BYTES
)


def counts_for_value(spec: FieldSpec, value: float) -> int:
    """Nearest counts for ``value`` (°C for temperatures); raises if not representable."""
    if not math.isfinite(value):
        raise EncodeError(f"field {spec.name!r}: cannot encode non-finite value {value}")
    in_unit = from_celsius(value, spec.unit) if spec.is_temperature else value
    counts = round((in_unit - spec.offset) / spec.scale)
    if not spec.min_counts <= counts <= spec.max_counts:
        raise EncodeError(f"field {spec.name!r}: {value} needs {counts} counts, outside "
                          f"{spec.min_counts}..{spec.max_counts} for {spec.hex_digits} digits")
    return counts


def encode_counts(layout: FrameLayout, counts: Mapping[str, int]) -> bytes:
    """Frame carrying the given counts for every field of ``layout`` (uppercase hex)."""
    missing = [spec.name for spec in layout.fields if spec.name not in counts]
    if missing:
        raise EncodeError(f"no counts given for field(s) {missing}")
    digits = []
    for spec in layout.fields:
        value = counts[spec.name]
        if not spec.min_counts <= value <= spec.max_counts:
            raise EncodeError(f"field {spec.name!r}: counts {value} outside "
                              f"{spec.min_counts}..{spec.max_counts}")
        digits.append(f"{spec.raw_from_counts(value):0{spec.hex_digits}X}")
    payload = "".join(digits).encode("ascii")
    checksum = b""
    if layout.checksum_digits:
        checksum_value = compute_checksum(layout.checksum_kind, payload)
        checksum = f"{checksum_value:0{layout.checksum_digits}X}".encode("ascii")
    if layout.checksum_position == CHECKSUM_SUFFIX:
        body = payload + layout.checksum_separator + checksum
    else:
        body = checksum + layout.checksum_separator + payload
    return layout.start_marker + body + layout.terminator


def encode_values(layout: FrameLayout, values: Mapping[str, float]) -> bytes:
    """Frame for field values (°C for temperatures), each rounded to the nearest count."""
    missing = [spec.name for spec in layout.fields if spec.name not in values]
    if missing:
        raise EncodeError(f"no value given for field(s) {missing}")
    return encode_counts(layout, {
        spec.name: counts_for_value(spec, values[spec.name]) for spec in layout.fields
    })


def encode_temperatures(air_temperature_c: float, pavement_temperature_c: float,
                        layout: FrameLayout = DEFAULT_LAYOUT,
                        extra_values: Mapping[str, float] | None = None) -> bytes:
    """Frame for an air and a pavement temperature in °C; other fields default to 0."""
    values = {spec.name: 0.0 for spec in layout.fields}
    values.update(extra_values or {})
    values[AIR_TEMPERATURE] = air_temperature_c
    values[PAVEMENT_TEMPERATURE] = pavement_temperature_c
    return encode_values(layout, values)


def flip_bit(frame: bytes, rng: random.Random) -> bytes:
    """Flip one random bit of one random byte."""
    corrupted = bytearray(frame)
    corrupted[rng.randrange(len(frame))] ^= 1 << rng.randrange(8)
    return bytes(corrupted)


def truncate(frame: bytes, rng: random.Random) -> bytes:
    """Keep a random non-empty proper prefix."""
    return frame[:rng.randrange(1, len(frame))]


def insert_garbage(frame: bytes, rng: random.Random, max_length: int = 40,
                   forbidden: bytes = b"") -> bytes:
    """Insert 1..max_length random bytes (none of ``forbidden``) inside the frame."""
    allowed = bytes(byte for byte in range(256) if byte not in forbidden)
    garbage = bytes(rng.choice(allowed) for _ in range(rng.randint(1, max_length)))
    where = rng.randrange(1, len(frame))
    return frame[:where] + garbage + frame[where:]


def replace_with_non_hex(frame: bytes, layout: FrameLayout, rng: random.Random) -> bytes:
    """Replace one payload or checksum digit by a printable non-hex, non-framing byte."""
    body_offset = len(layout.start_marker)
    positions = [
        body_offset + index
        for where in (layout.payload_slice, layout.checksum_slice)
        for index in range(where.start, where.stop)
    ]
    framing = layout.start_marker + layout.terminator + layout.checksum_separator
    choices = bytes(byte for byte in _NON_HEX_CANDIDATES if byte not in framing)
    corrupted = bytearray(frame)
    corrupted[rng.choice(positions)] = rng.choice(choices)
    return bytes(corrupted)


def corrupt_frame(frame: bytes, layout: FrameLayout, rng: random.Random) -> bytes:
    """Apply one randomly chosen corruption; garbage never contains the start marker."""
    corruptions: tuple[Callable[[], bytes], ...] = (
        lambda: flip_bit(frame, rng),
        lambda: truncate(frame, rng),
        lambda: insert_garbage(frame, rng, forbidden=layout.start_marker),
        lambda: replace_with_non_hex(frame, layout, rng),
    )
    return rng.choice(corruptions)()

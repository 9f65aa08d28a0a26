"""Corruptions of RoadWatch frames, for the simulator and the tests (report §3.1).

``corrupt_frame`` applies one fault the checksum catches (a bit flip, truncation, a non-hex
digit) or catches but for a negligible share (garbage inside the frame).
``checksum_passing_flips`` lists the faults it cannot catch: the same bit flipped in two
payload characters.
"""

from collections.abc import Callable
import random

from .frame import HEX_DIGITS, PAYLOAD_LENGTH, SEPARATOR, START, TERMINATOR

_NON_HEX = bytes(byte for byte in range(0x21, 0x7F)
                 if byte not in HEX_DIGITS + START + SEPARATOR + TERMINATOR)
_PAYLOAD = range(len(START), len(START) + PAYLOAD_LENGTH)


def flip_bit(frame: bytes, rng: random.Random) -> bytes:
    """Flip one random bit of one random byte."""
    corrupted = bytearray(frame)
    corrupted[rng.randrange(len(frame))] ^= 1 << rng.randrange(8)
    return bytes(corrupted)


def truncate(frame: bytes, rng: random.Random) -> bytes:
    """Keep a random non-empty proper prefix."""
    return frame[:rng.randrange(1, len(frame))]


def insert_garbage(frame: bytes, rng: random.Random, max_length: int = 40) -> bytes:
    """Insert 1..max_length random bytes, never the start marker, inside the frame."""
    allowed = bytes(byte for byte in range(256) if byte not in START)
    garbage = bytes(rng.choice(allowed) for _ in range(rng.randint(1, max_length)))
    where = rng.randrange(1, len(frame))
    return frame[:where] + garbage + frame[where:]


def replace_with_non_hex(frame: bytes, rng: random.Random) -> bytes:
    """Replace one payload or checksum digit by a printable non-hex, non-framing byte."""
    positions = [*_PAYLOAD, len(frame) - len(TERMINATOR) - 2, len(frame) - len(TERMINATOR) - 1]
    corrupted = bytearray(frame)
    corrupted[rng.choice(positions)] = rng.choice(_NON_HEX)
    return bytes(corrupted)


def corrupt_frame(frame: bytes, rng: random.Random) -> bytes:
    """Apply one of the corruptions above, chosen at random."""
    corruptions: tuple[Callable[[bytes, random.Random], bytes], ...] = (
        flip_bit, truncate, insert_garbage, replace_with_non_hex)
    return rng.choice(corruptions)(frame, rng)


def checksum_passing_flips(frame: bytes) -> list[bytes]:
    """Every frame made from ``frame`` by flipping one bit in two payload characters that
    stay hex digits: the XOR checksum still matches."""
    result = []
    for bit in range(8):
        for first in _PAYLOAD:
            for second in _PAYLOAD[first - _PAYLOAD.start + 1:]:
                corrupted = bytearray(frame)
                corrupted[first] ^= 1 << bit
                corrupted[second] ^= 1 << bit
                if corrupted[first] in HEX_DIGITS and corrupted[second] in HEX_DIGITS:
                    result.append(bytes(corrupted))
    return result

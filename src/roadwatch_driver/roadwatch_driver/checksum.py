"""8-bit frame checksums of the RoadWatch frame layouts (report §3.1)."""

from functools import reduce
from operator import xor

CHECKSUM_NONE = "none"
CHECKSUM_XOR8 = "xor8"
CHECKSUM_SUM8 = "sum8"

#: Number of hex digits each checksum kind occupies in a frame.
CHECKSUM_HEX_DIGITS: dict[str, int] = {CHECKSUM_NONE: 0, CHECKSUM_XOR8: 2, CHECKSUM_SUM8: 2}


def compute_checksum(kind: str, payload: bytes) -> int:
    """Checksum of the payload's ASCII bytes: XOR of all bytes or their sum modulo 256.

    ``none`` returns 0; unknown kinds raise ``KeyError`` (layouts validate the kind).
    """
    if CHECKSUM_HEX_DIGITS[kind] == 0:
        return 0
    if kind == CHECKSUM_XOR8:
        return reduce(xor, payload, 0)
    return sum(payload) & 0xFF

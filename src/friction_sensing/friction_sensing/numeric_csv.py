"""Numeric CSV tables: a vectorised reader for clean files, a careful one for the rest.

The fast path parses plain decimals (``-12.345``) of at most 16 digits on each side of
the point with integer arithmetic on whole columns, and divides by a power of ten once,
so each value is the correctly rounded double that ``float()`` gives. Fields it cannot
take (exponents, ``nan``, spaces) go through ``float()``; a part with empty fields, blank
lines or rows of the wrong length is read line by line, and a bad line is named. The file
is parsed a megabyte of whole lines at a time (bounded memory, arrays that stay in cache).
"""

from collections.abc import Sequence

import numpy as np

from friction_sensing.errors import InputDataError

_COMMA, _NEWLINE, _POINT, _MINUS = (ord(c) for c in ',\n.-')
_ZEROS = np.uint64(0x3030303030303030)
_HIGH_NIBBLES = np.uint64(0xF0F0F0F0F0F0F0F0)
_SIX = np.uint64(0x0606060606060606)
_LOW_BYTES = np.uint64(0x000000FF000000FF)
_KEEP = np.array([(2**64 - 1) << (8 * (8 - n)) & (2**64 - 1) for n in range(9)], np.uint64)
_POW10_INT = 10 ** np.arange(19, dtype=np.uint64)
_POW10 = 10.0 ** np.arange(19)
_EXACT = 2**53
_CHUNK_BYTES = 1 << 20  # parsed at a time: bounded memory, arrays in cache
_MAX_DIGITS = 16
_MAX_TOTAL_DIGITS = 18


def parse_table(
    body: bytes, names: Sequence[str], usecols: Sequence[int], first_line: int
) -> np.ndarray:
    """Rows of ``len(names)`` comma-separated numbers -> float array of the ``usecols``.

    ``body`` has ``\\n`` line ends. Empty fields and ``nan`` read as nan. ``first_line``
    is the file's line number of the first row, for the messages of ``InputDataError``.
    """
    if not body.endswith(b'\n'):
        body += b'\n'
    tables = []
    start = 0
    while start < len(body):
        end = body.find(b'\n', start + _CHUNK_BYTES - 1) + 1 or len(body)
        chunk = body[start:end]
        table = _parse_clean(chunk, len(names), usecols)
        if table is None:
            table = _parse_lines(chunk, names, usecols, first_line)
        tables.append(table)
        first_line += chunk.count(b'\n')
        start = end
    return np.concatenate(tables)


def _parse_clean(body: bytes, width: int, usecols: Sequence[int]) -> np.ndarray | None:
    """The vectorised parse, or None if the file is not one row of ``width`` non-empty
    numeric fields per line."""
    chars = np.frombuffer(body, np.uint8)
    newline = chars == _NEWLINE
    ends = np.flatnonzero(newline | (chars == _COMMA))
    rows = ends.size // width
    line_ends = ends[width - 1 :: width]
    if ends.size % width or line_ends.size != np.count_nonzero(newline):
        return None
    if not np.all(newline[line_ends]):
        return None
    starts = np.empty_like(ends)
    starts[0] = 0
    starts[1:] = ends[:-1] + 1
    if np.any(starts == ends):
        return None
    points = np.flatnonzero(chars == _POINT)
    field_of_point = np.searchsorted(ends, points)
    first = np.ones(points.size, bool)
    first[1:] = field_of_point[1:] != field_of_point[:-1]
    point = ends.copy()
    point[field_of_point[first]] = points[first]

    def used(per_field: np.ndarray) -> np.ndarray:
        return per_field.reshape(rows, width)[:, usecols].ravel()

    starts, ends, point = used(starts), used(ends), used(point)
    values = _decimals(body, chars, starts, ends, point)
    for index in np.flatnonzero(np.isnan(values)):  # exponents, spaces, 'nan'
        try:
            values[index] = float(body[starts[index] : ends[index]])
        except ValueError:
            return None
    return values.reshape(rows, len(usecols))


def _decimals(
    body: bytes, chars: np.ndarray, starts: np.ndarray, ends: np.ndarray, point: np.ndarray
) -> np.ndarray:
    """Values of the fields ``body[starts:ends]`` (``point``: their first '.', or the end)
    that are plain decimals; nan for the others."""
    negative = chars[starts] == _MINUS
    int_digits = point - starts - negative
    frac_digits = np.maximum(ends - point - 1, 0)
    padded = b'0' * 8 + body
    windows = np.ndarray((len(padded) - 7,), '<u8', padded, 0, (1,))
    int_part, int_ok = _digit_runs(windows, point, int_digits)
    frac_part, frac_ok = _digit_runs(windows, ends, frac_digits)
    ok = (
        int_ok
        & frac_ok
        & (int_digits + frac_digits > 0)
        & (int_digits <= _MAX_DIGITS)
        & (frac_digits <= _MAX_DIGITS)
        & (int_digits + frac_digits <= _MAX_TOTAL_DIGITS)
    )
    frac_digits[~ok] = 0
    mantissa = int_part * _POW10_INT[frac_digits] + frac_part
    ok &= mantissa <= _EXACT
    values = mantissa.astype(np.float64) / _POW10[frac_digits]
    values[negative] *= -1.0
    values[~ok] = np.nan
    return values


def _digit_runs(
    windows: np.ndarray, ends: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The integers written by the ``counts`` (at most 16) digits before each of ``ends``,
    and whether those bytes are all digits."""
    value, ok = _eight_digits(windows, ends, np.minimum(counts, 8))
    long = np.flatnonzero(counts > 8)
    if long.size:
        high, high_ok = _eight_digits(windows, ends[long] - 8, np.minimum(counts[long] - 8, 8))
        value[long] += high * np.uint64(10**8)
        ok[long] &= high_ok
    return value, ok


def _eight_digits(
    windows: np.ndarray, ends: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """SWAR parse of up to 8 ASCII digits ending before each of ``ends`` (little-endian
    uint64 loads; the bytes before the run count as '0')."""
    word = windows[ends]  # bytes ends-8 .. ends-1 of the body (8 bytes of '0' before it)
    keep = _KEEP[counts]
    word = (word & keep) | (_ZEROS & ~keep)
    ok = ((word & _HIGH_NIBBLES) == _ZEROS) & (((word + _SIX) & _HIGH_NIBBLES) == _ZEROS)
    word = word - _ZEROS
    word = word * np.uint64(10) + (word >> np.uint64(8))
    word = (
        (word & _LOW_BYTES) * np.uint64(100 + (1000000 << 32))
        + ((word >> np.uint64(16)) & _LOW_BYTES) * np.uint64(1 + (10000 << 32))
    ) >> np.uint64(32)
    return word, ok


def _parse_lines(
    body: bytes, names: Sequence[str], usecols: Sequence[int], first_line: int
) -> np.ndarray:
    """Line-by-line parse: blank lines skipped, empty fields and 'nan' read as nan."""
    width = len(names)
    rows = []
    for number, line in enumerate(body.split(b'\n'), start=first_line):
        if not line.strip():
            continue
        fields = line.split(b',')
        if len(fields) != width:
            raise InputDataError(f'line {number} has {len(fields)} fields, the header has {width}')
        row = []
        for column in usecols:
            text = fields[column].strip()
            try:
                row.append(float(text) if text else np.nan)
            except ValueError:
                shown = text.decode('utf-8', 'replace')
                raise InputDataError(
                    f'line {number}, column {names[column]}: {shown!r} is not a number'
                ) from None
        rows.append(row)
    return np.array(rows, dtype=np.float64).reshape(len(rows), len(usecols))

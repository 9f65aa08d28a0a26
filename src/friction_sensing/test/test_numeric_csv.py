"""The numeric CSV parser: the vectorised path equals float() bit for bit."""

import numpy as np
import pytest

from friction_sensing import numeric_csv
from friction_sensing.errors import InputDataError
from friction_sensing.numeric_csv import parse_table

NAMES = ('a', 'b', 'c', 'd')


def values(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    scaled = rng.standard_normal(40000) * 10.0 ** rng.integers(-9, 10, 40000)
    return np.concatenate([scaled, [0.0, -0.0, 1e300, 123456789012345678.0, 2.0**53 + 1]])


@pytest.mark.parametrize('fmt', ['%.6f', '%.9g', '%.17g', '%.15f', '%.3f', '%d', '%r'])
def test_every_field_is_the_double_float_reads(fmt):
    texts = [fmt % v if fmt != '%r' else repr(float(v)) for v in values()]
    texts = texts[: len(texts) // 4 * 4]
    body = ''.join(','.join(texts[i : i + 4]) + '\n' for i in range(0, len(texts), 4))
    table = parse_table(body.encode(), NAMES, [0, 1, 2, 3], first_line=2)
    expected = np.array([float(t) for t in texts]).reshape(-1, 4)
    np.testing.assert_array_equal(table.view(np.int64), expected.view(np.int64))


def test_only_the_used_columns_are_read_and_their_order_is_kept():
    body = b'1.5,x,-2,9\n3,y,.25,9\n'
    table = parse_table(body, NAMES, [2, 0], first_line=2)
    np.testing.assert_array_equal(table, [[-2.0, 1.5], [0.25, 3.0]])


def test_empty_fields_nan_and_blank_lines():
    body = b'1,,nan,4\n\n5,6, 7 ,+8\n'
    table = parse_table(body, NAMES, [0, 1, 2, 3], first_line=2)
    np.testing.assert_array_equal(table, [[1.0, np.nan, np.nan, 4.0], [5.0, 6.0, 7.0, 8.0]])


@pytest.mark.parametrize(
    ('body', 'message'),
    [
        (b'1,2,3,4\n1,2,3\n', 'line 11 has 3 fields, the header has 4'),
        (b'1,2,3,4\n1,2,3,4,5\n', 'line 11 has 5 fields, the header has 4'),
        (b'1,2,3,4\n1,2.3.4,3,4\n', "line 11, column b: '2.3.4' is not a number"),
        (b'1,2,3,4\n1,2,-,4\n', "line 11, column c: '-' is not a number"),
    ],
)
def test_a_bad_row_is_named_by_its_line(body, message):
    with pytest.raises(InputDataError) as raised:
        parse_table(body, NAMES, [0, 1, 2, 3], first_line=10)
    assert str(raised.value) == message


def test_parts_of_a_few_lines_give_the_same_table_and_line_numbers(monkeypatch):
    texts = [repr(float(v)) for v in values(1)[:4000]]
    body = ''.join(','.join(texts[i : i + 4]) + '\n' for i in range(0, len(texts), 4))
    whole = parse_table(body.encode(), NAMES, [0, 1, 2, 3], first_line=2)
    monkeypatch.setattr(numeric_csv, '_CHUNK_BYTES', 100)
    parts = parse_table(body.encode(), NAMES, [0, 1, 2, 3], first_line=2)
    np.testing.assert_array_equal(parts.view(np.int64), whole.view(np.int64))
    lines = body.splitlines()
    lines[700] = '1,2,,4'  # an empty field: that part is read line by line
    lines[900] = '1,2,3'
    with pytest.raises(InputDataError, match=r'^line 902 has 3 fields, the header has 4$'):
        parse_table(('\n'.join(lines) + '\n').encode(), NAMES, [0, 1, 2, 3], first_line=2)

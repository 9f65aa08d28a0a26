"""Tests of the frame encoder, the inverse of the decoder (report §3.1)."""

import random

import pytest

from roadwatch_driver.errors import EncodeError
from roadwatch_driver.frame import FrameDecoder, encode, encode_counts

HALF_COUNT_C = 0.05 * 5.0 / 9.0   # half of 0.1 degF, in degC


def test_encode_counts_gives_the_documented_frames() -> None:
    assert encode_counts(320, 145) == b'$01400091*0D\r\n'
    assert encode_counts(-40, -220) == b'$FFD8FF24*7A\r\n'


def test_encode_round_trips_within_half_a_count() -> None:
    rng = random.Random(3)
    decoder = FrameDecoder()
    for _ in range(500):
        air_c, pavement_c = rng.uniform(-50.0, 60.0), rng.uniform(-50.0, 80.0)
        (reading,) = decoder.feed(encode(air_c, pavement_c), 0.0)
        assert abs(reading.air_temperature_c - air_c) <= HALF_COUNT_C + 1e-12
        assert abs(reading.pavement_temperature_c - pavement_c) <= HALF_COUNT_C + 1e-12


def test_unrepresentable_values_are_rejected() -> None:
    assert encode(0.0, 0.0) == encode_counts(320, 320)
    with pytest.raises(EncodeError, match=r'air_temperature: counts 36320 outside -32768\.\.'):
        encode(2000.0, 0.0)
    with pytest.raises(EncodeError, match=r'pavement_temperature: .*non-finite'):
        encode(0.0, float('nan'))
    with pytest.raises(EncodeError, match='counts 40000'):
        encode_counts(40000, 0)

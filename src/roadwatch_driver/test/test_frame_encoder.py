"""Tests of the frame encoder and the corruption helpers (report §3.1)."""

import random

import pytest

from roadwatch_driver.errors import EncodeError
from roadwatch_driver.frame_decoder import DecoderCounters, FrameDecoder
from roadwatch_driver.frame_encoder import (
    corrupt_frame,
    counts_for_value,
    encode_counts,
    encode_temperatures,
    encode_values,
    flip_bit,
    insert_garbage,
    replace_with_non_hex,
    truncate,
)
from roadwatch_driver.frame_layout import DEFAULT_LAYOUT, FrameLayout

HALF_COUNT_C = 0.05 * 5.0 / 9.0   # half of 0.1 degF, in degC


def test_encode_counts_gives_the_documented_frames() -> None:
    assert encode_counts(DEFAULT_LAYOUT, {'air_temperature': 320,
                                          'pavement_temperature': 145}) == b'$01400091*0D\r\n'
    assert encode_counts(DEFAULT_LAYOUT, {'air_temperature': -40,
                                          'pavement_temperature': -220}) == b'$FFD8FF24*7A\r\n'


def test_encode_temperatures_round_trips_within_half_a_count() -> None:
    rng = random.Random(3)
    decoder = FrameDecoder()
    for _ in range(500):
        air_c, pavement_c = rng.uniform(-50.0, 60.0), rng.uniform(-50.0, 80.0)
        (reading,) = decoder.feed(encode_temperatures(air_c, pavement_c), 0.0)
        assert abs(reading.air_temperature_c - air_c) <= HALF_COUNT_C + 1e-12
        assert abs(reading.pavement_temperature_c - pavement_c) <= HALF_COUNT_C + 1e-12


def test_prefix_sum8_layout_with_extra_field_round_trips() -> None:
    layout = FrameLayout.from_dict({
        'start_marker': '<', 'terminator': '>', 'checksum_kind': 'sum8',
        'checksum_position': 'prefix', 'checksum_separator': '',
        'fields': [{'name': 'status', 'hex_digits': 2, 'signed': False, 'unit': 'none'},
                   {'name': 'air_temperature', 'hex_digits': 3, 'scale': 0.25, 'unit': 'C'},
                   {'name': 'pavement_temperature', 'hex_digits': 3, 'scale': 0.25,
                    'unit': 'C'}],
    })
    frame = encode_temperatures(-7.25, 3.5, layout, extra_values={'status': 17.0})
    # −7.25 / 0.25 = −29 -> 0xFE3 (12-bit); 3.5 / 0.25 = 14 -> 0x00E; status 0x11.
    payload = b'11FE300E'
    assert frame == b'<' + f'{sum(payload) & 0xFF:02X}'.encode() + payload + b'>'
    (reading,) = FrameDecoder(layout).feed(frame, 0.0)
    assert (reading.air_temperature_c, reading.pavement_temperature_c) == (-7.25, 3.5)
    assert reading.extra_fields == (('status', 17.0),)


def test_unrepresentable_values_are_rejected() -> None:
    air = DEFAULT_LAYOUT.field('air_temperature')
    assert counts_for_value(air, 0.0) == 320
    with pytest.raises(EncodeError, match=r'outside -32768\.\.32767'):
        counts_for_value(air, 2000.0)
    with pytest.raises(EncodeError, match='non-finite'):
        counts_for_value(air, float('nan'))
    with pytest.raises(EncodeError, match='pavement_temperature'):
        encode_values(DEFAULT_LAYOUT, {'air_temperature': 0.0})
    with pytest.raises(EncodeError, match='counts 40000'):
        encode_counts(DEFAULT_LAYOUT, {'air_temperature': 40000, 'pavement_temperature': 0})


FRAME = b'$01400091*0D\r\n'


def test_flip_bit_changes_exactly_one_bit() -> None:
    rng = random.Random(1)
    for _ in range(200):
        corrupted = flip_bit(FRAME, rng)
        difference = sum((a ^ b).bit_count() for a, b in zip(FRAME, corrupted, strict=True))
        assert difference == 1


def test_truncate_and_garbage_shapes() -> None:
    rng = random.Random(2)
    for _ in range(200):
        cut = truncate(FRAME, rng)
        assert 1 <= len(cut) < len(FRAME) and FRAME.startswith(cut)
        longer = insert_garbage(FRAME, rng, max_length=5, forbidden=b'$')
        assert len(FRAME) < len(longer) <= len(FRAME) + 5
        assert longer.count(b'$') == 1 and longer.startswith(b'$')
        assert longer.endswith(FRAME[-1:])


def test_each_corruption_is_rejected_by_the_decoder() -> None:
    rng = random.Random(4)
    (clean,) = FrameDecoder().feed(FRAME, 0.0)
    decoder = FrameDecoder()
    for _ in range(2000):
        assert decoder.feed(replace_with_non_hex(FRAME, DEFAULT_LAYOUT, rng), 0.0) == []
    assert decoder.counters == DecoderCounters(non_hex=2000)
    for _ in range(2000):
        corrupted = corrupt_frame(FRAME, DEFAULT_LAYOUT, rng)
        readings = decoder.feed(corrupted + b'\r\n', 0.0)   # terminate truncated frames
        assert all(r == clean for r in readings)   # nothing but the value that was sent
    assert decoder.counters.frames_rejected > 1500

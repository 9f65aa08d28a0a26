"""Tests of the frame corruptions used by the simulator and the tests (report §3.1)."""

import random

from roadwatch_driver.faults import (
    checksum_passing_flips,
    corrupt_frame,
    flip_bit,
    insert_garbage,
    replace_with_non_hex,
    truncate,
)
from roadwatch_driver.frame import DecoderCounters, FrameDecoder, encode_counts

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
        longer = insert_garbage(FRAME, rng, max_length=5)
        assert len(FRAME) < len(longer) <= len(FRAME) + 5
        assert longer.count(b'$') == 1 and longer.startswith(b'$')
        assert longer.endswith(FRAME[-1:])


def test_each_corruption_is_rejected_by_the_decoder() -> None:
    rng = random.Random(4)
    (clean,) = FrameDecoder().feed(FRAME, 0.0)
    decoder = FrameDecoder()
    for _ in range(2000):
        assert decoder.feed(replace_with_non_hex(FRAME, rng), 0.0) == []
    assert decoder.counters == DecoderCounters(non_hex=2000)
    for _ in range(2000):
        corrupted = corrupt_frame(FRAME, rng)
        readings = decoder.feed(corrupted + b'\r\n', 0.0)   # terminate truncated frames
        assert all(r == clean for r in readings)   # nothing but the value that was sent
    assert decoder.counters.frames_rejected > 1500


def f_of(celsius: float) -> float:
    return round(celsius * 9 / 5 + 32, 6)


def test_checksum_passing_flips_decode_to_values_never_sent() -> None:
    sent = encode_counts(777, 896)                # air 77.7 degF, pavement 89.6 degF
    frames = checksum_passing_flips(sent)
    assert len(frames) == len(set(frames)) > 20
    assert all(sum((a ^ b).bit_count() for a, b in zip(frame, sent, strict=True)) == 2
               for frame in frames)
    decoder = FrameDecoder()
    values = {(f_of(r.air_temperature_c), f_of(r.pavement_temperature_c))
              for frame in frames for r in decoder.feed(frame, 0.0)}
    counters = decoder.counters
    assert counters.frames_ok + counters.out_of_range == len(frames)   # no other rejection
    assert counters.frames_ok >= 20
    assert (77.7, 89.6) not in values             # no A-F digit: every flip changes a value
    # the corruptions seen in the field: pavement 89.6 as 76.8, air 77.7 as 52.1 degF
    assert any(pavement == 76.8 for _, pavement in values)
    assert any(air == 52.1 for air, _ in values)

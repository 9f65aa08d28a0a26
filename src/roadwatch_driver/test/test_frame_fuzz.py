"""Fuzz and property tests: the decoder never crashes and never invents a value (§3.1)."""

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from roadwatch_driver.faults import (
    corrupt_frame,
    flip_bit,
    insert_garbage,
    replace_with_non_hex,
    truncate,
)
from roadwatch_driver.frame import FrameDecoder, Reading, checksum, encode_counts

AIR_COUNTS = (-600, 1400)          # default valid range -60..140 degF at 0.1 degF
PAVEMENT_COUNTS = (-600, 1800)     # -60..180 degF


def celsius_of(counts: int) -> float:
    """Reference conversion of 0.1 degF counts to degC, written out independently."""
    return (counts * 0.1 - 32.0) * 5.0 / 9.0


def frame_of(air: int, pavement: int) -> bytes:
    return encode_counts(air, pavement)


def short_frame_of(air: int, pavement: int) -> bytes:
    """A well-formed frame of 3-digit fields: the wrong length for the RoadWatch frame."""
    payload = f'{air % 4096:03X}{pavement % 4096:03X}'.encode()
    return b'$' + payload + b'*' + f'{checksum(payload):02X}'.encode() + b'\r\n'


def values(readings: list[Reading]) -> list[tuple[float, float]]:
    return [(r.air_temperature_c, r.pavement_temperature_c) for r in readings]


def test_ten_thousand_random_and_corrupted_frames() -> None:
    rng = random.Random(20_240_501)
    index_of: dict[tuple[float, float], int] = {}
    intact: set[int] = set()
    corrupted: set[int] = set()
    out_of_range = wrong_length = 0
    parts = []
    while len(index_of) < 10_000:
        air, pavement = rng.randint(*AIR_COUNTS), rng.randint(*PAVEMENT_COUNTS)
        key = (celsius_of(air), celsius_of(pavement))
        if key in index_of:
            continue                                  # every sent value is unique
        index = index_of[key] = len(index_of)
        frame = frame_of(air, pavement)
        kind = rng.random()
        if kind < 0.25:
            parts.append(corrupt_frame(frame, rng))
            corrupted.add(index)
        elif kind < 0.30:
            parts.append(frame_of(rng.randint(1401, 4000), pavement))
            out_of_range += 1
        elif kind < 0.35:
            parts.append(short_frame_of(air, pavement))
            wrong_length += 1
        else:
            if kind < 0.40:                           # marker-free noise before the frame
                parts.append(bytes(rng.choice(b'\x00\r\n*0123456789ABCDEFxyz\xff')
                                   for _ in range(rng.randint(1, 60))))
            parts.append(frame)
            intact.add(index)
    stream = b''.join(parts)
    decoder = FrameDecoder()
    readings: list[Reading] = []
    position = 0
    while position < len(stream):
        size = rng.randint(1, 64)
        readings += decoder.feed(stream[position:position + size], float(position))
        assert decoder.buffered_bytes <= decoder.max_frame_bytes
        position += size
    decoded = [index_of[value] for value in values(readings)]   # KeyError = invented value
    assert decoded == sorted(set(decoded))                      # in order, no duplicates
    assert intact <= set(decoded) <= intact | corrupted
    counters = decoder.counters
    assert counters.frames_ok == len(readings)
    assert counters.out_of_range == out_of_range
    assert counters.bad_length >= wrong_length
    for kind in ('bad_checksum', 'truncated', 'non_hex', 'bad_length', 'bad_separator',
                 'overflow'):
        assert getattr(counters, kind) > 0, kind
    assert len(corrupted) - (len(decoded) - len(intact)) <= counters.frames_rejected


COUNTS = st.tuples(st.integers(*AIR_COUNTS), st.integers(*PAVEMENT_COUNTS))
CORRUPTIONS = st.sampled_from(['none', 'flip', 'truncate', 'garbage', 'non_hex'])


def corrupt(frame: bytes, how: str, rng: random.Random) -> bytes:
    if how == 'flip':
        return flip_bit(frame, rng)
    if how == 'truncate':
        return truncate(frame, rng)
    if how == 'garbage':
        return insert_garbage(frame, rng)
    if how == 'non_hex':
        return replace_with_non_hex(frame, rng)
    return frame


@settings(max_examples=300, deadline=None)
@given(pieces=st.lists(st.tuples(COUNTS, CORRUPTIONS), max_size=25,
                       unique_by=lambda piece: piece[0]),
       seed=st.integers(0, 2**32), chunk=st.integers(1, 40))
def test_corrupted_streams_only_yield_sent_values(
        pieces: list[tuple[tuple[int, int], str]], seed: int, chunk: int) -> None:
    rng = random.Random(seed)
    stream = b''.join(corrupt(frame_of(*counts), how, rng) for counts, how in pieces)
    sent = [(celsius_of(air), celsius_of(pavement)) for (air, pavement), _ in pieces]
    must_see = [value for value, (_, how) in zip(sent, pieces, strict=True) if how == 'none']
    decoder = FrameDecoder()
    got = values([r for i in range(0, len(stream), chunk)
                  for r in decoder.feed(stream[i:i + chunk], 0.0)])
    assert all(value in sent for value in got)
    remaining = iter(got)
    assert all(value in remaining for value in must_see)        # intact frames, in order


@settings(max_examples=300, deadline=None)
@given(noise=st.lists(st.binary(max_size=50), max_size=10), frames=st.lists(COUNTS, max_size=10))
def test_arbitrary_bytes_never_raise_and_never_hide_intact_frames(
        noise: list[bytes], frames: list[tuple[int, int]]) -> None:
    stream = b''
    for index, counts in enumerate(frames):
        stream += (noise[index] if index < len(noise) else b'') + frame_of(*counts)
    stream += b''.join(noise[len(frames):])
    decoder = FrameDecoder()
    got = values(decoder.feed(stream, 0.0))
    assert decoder.counters.frames_ok == len(got)
    assert decoder.buffered_bytes <= decoder.max_frame_bytes
    remaining = iter(got)
    assert all((celsius_of(a), celsius_of(p)) in remaining for a, p in frames)


@settings(max_examples=500, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_never_raise(data: bytes) -> None:
    decoder = FrameDecoder()
    readings = decoder.feed(data, 0.0) + decoder.feed(data[::-1], 1.0)
    assert decoder.counters.frames_ok == len(readings)
    assert decoder.buffered_bytes <= decoder.max_frame_bytes

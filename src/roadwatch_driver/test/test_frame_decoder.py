"""Tests of the streaming RoadWatch frame decoder (report §3.1) on hand-built frames."""

from dataclasses import asdict
import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from roadwatch_driver.errors import ConfigError
from roadwatch_driver.frame import (
    BODY_LENGTH,
    FRAME_LENGTH,
    DecoderCounters,
    FrameDecoder,
    Reading,
    encode_counts,
)


def f_to_c(temperature_f: float) -> float:
    return (temperature_f - 32.0) * 5.0 / 9.0


# Frames; checksums computed by hand (XOR of the 8 ASCII payload digits).
FRAME_32_0_AND_14_5 = b'$01400091*0D\r\n'    # 320 and 145 counts of 0.1 degF
FRAME_MINUS_4_AND_MINUS_22 = b'$FFD8FF24*7A\r\n'  # -40 and -220 counts
FRAME_21_5_AND_10_2 = b'$00D70066*73\r\n'    # 215 and 102 counts
FRAME_AIR_140_0 = b'$05780091*02\r\n'        # air exactly at valid_max (140.0 degF)
FRAME_AIR_140_1 = b'$05790091*03\r\n'        # air just above valid_max

KNOWN_FRAMES = [
    (FRAME_32_0_AND_14_5, 0.0, f_to_c(14.5)),
    (FRAME_MINUS_4_AND_MINUS_22, -20.0, -30.0),
    (FRAME_21_5_AND_10_2, f_to_c(21.5), f_to_c(10.2)),
    (FRAME_AIR_140_0, 60.0, f_to_c(14.5)),
    (b'$00C80078*74\r\n', f_to_c(20.0), f_to_c(12.0)),
    (b'$05780708*05\r\n', 60.0, f_to_c(180.0)),     # both at their valid_max
    (b'$ffd8ff24*5a\r\n', -20.0, -30.0),      # lower-case hex, checksum over lower case
]


def decode_all(data: bytes, decoder: FrameDecoder | None = None) -> list[Reading]:
    return (decoder or FrameDecoder()).feed(data, 7.5)


@pytest.mark.parametrize(('frame', 'air_c', 'pavement_c'), KNOWN_FRAMES)
def test_known_frames_decode_to_exact_values(frame: bytes, air_c: float,
                                             pavement_c: float) -> None:
    decoder = FrameDecoder()
    (reading,) = decoder.feed(frame, 7.5)
    assert reading.air_temperature_c == pytest.approx(air_c, abs=1e-12)
    assert reading.pavement_temperature_c == pytest.approx(pavement_c, abs=1e-12)
    assert reading.receive_time_s == 7.5
    assert decoder.counters == DecoderCounters(frames_ok=1)


@pytest.mark.parametrize(('data', 'expected'), [
    (b'$01400091*0E\r\n', {'bad_checksum': 1}),
    (b'$0140' + FRAME_32_0_AND_14_5, {'truncated': 1, 'frames_ok': 1}),
    (b'$0140009G*0D\r\n', {'non_hex': 1}),
    (b'$0140 091*0D\r\n', {'non_hex': 1}),
    (b'$01400091*0_\r\n', {'non_hex': 1}),
    (b'$014000910*0D\r\n', {'bad_length': 1}),
    (b'$\r\n', {'bad_length': 1}),
    (b'$01400091+0D\r\n', {'bad_separator': 1}),
    (FRAME_AIR_140_1, {'out_of_range': 1}),
    (b'$' + b'x' * 40 + FRAME_32_0_AND_14_5, {'overflow': 1, 'discarded_bytes': 40,
                                               'frames_ok': 1}),
    (b'noise\r\n' + FRAME_32_0_AND_14_5, {'discarded_bytes': 7, 'frames_ok': 1}),
])
def test_every_error_kind_is_counted_once(data: bytes, expected: dict[str, int]) -> None:
    decoder = FrameDecoder()
    readings = decoder.feed(data, 0.0)
    assert decoder.counters == DecoderCounters(**expected)
    assert len(readings) == expected.get('frames_ok', 0)
    assert decoder.counters.frames_rejected == sum(
        count for kind, count in expected.items() if kind not in ('frames_ok',
                                                                  'discarded_bytes'))


def test_frame_geometry() -> None:
    assert (FRAME_LENGTH, BODY_LENGTH) == (14, 11)   # $ + 8 digits + * + 2 digits + CR LF
    assert encode_counts(-40, 0x7FFF) == b'$FFD87FFF*0D\r\n'   # two's complement


def test_frames_split_across_reads_byte_by_byte() -> None:
    stream = FRAME_32_0_AND_14_5 + FRAME_MINUS_4_AND_MINUS_22 + FRAME_21_5_AND_10_2
    decoder = FrameDecoder()
    readings = []
    for index in range(len(stream)):
        readings += decoder.feed(stream[index:index + 1], float(index))
    assert [reading.receive_time_s for reading in readings] == [13.0, 27.0, 41.0]
    assert [r.air_temperature_c for r in readings] == pytest.approx(
        [0.0, -20.0, f_to_c(21.5)], abs=1e-12)
    assert decoder.counters == DecoderCounters(frames_ok=3)
    assert decoder.buffered_bytes == 0


def test_resync_after_garbage_with_markers_and_hex() -> None:
    stream = (b'$12$AB*\r\n$0140' + FRAME_MINUS_4_AND_MINUS_22 + b'\x00\xff$'
              + FRAME_21_5_AND_10_2)
    decoder = FrameDecoder()
    readings = decoder.feed(stream, 0.0)
    assert [(r.air_temperature_c, r.pavement_temperature_c) for r in readings] == [
        pytest.approx((-20.0, -30.0), abs=1e-12),
        pytest.approx((f_to_c(21.5), f_to_c(10.2)), abs=1e-12)]
    assert decoder.counters == DecoderCounters(frames_ok=2, truncated=3, bad_length=1,
                                               discarded_bytes=2)


def test_buffer_stays_bounded_on_an_endless_frame() -> None:
    decoder = FrameDecoder()
    assert decoder.max_frame_bytes == 28
    decoder.feed(b'$', 0.0)
    for _ in range(100):
        assert decoder.feed(b'7' * 100, 0.0) == []
        assert decoder.buffered_bytes <= decoder.max_frame_bytes
    assert decoder.feed(FRAME_32_0_AND_14_5, 1.0)[0].air_temperature_c == 0.0
    assert decoder.counters == DecoderCounters(frames_ok=1, overflow=1,
                                               discarded_bytes=10_000)


def test_invalid_max_frame_bytes() -> None:
    with pytest.raises(ConfigError, match='max_frame_bytes'):
        FrameDecoder(max_frame_bytes=13)


PIECES = st.lists(st.one_of(
    st.tuples(st.integers(-600, 1400), st.integers(-600, 1800)),
    st.binary(max_size=40),
    st.sampled_from([b'$', b'\r\n', b'*', b'$0140', b'0091*0D\r\n', b'\r', b'\n']),
), max_size=30)


@settings(max_examples=300, deadline=None)
@given(pieces=PIECES, cuts=st.lists(st.integers(0, 2000), max_size=20))
def test_output_does_not_depend_on_how_the_stream_is_split(
        pieces: list[bytes | tuple[int, int]], cuts: list[int]) -> None:
    stream = b''.join(piece if isinstance(piece, bytes) else encode_counts(*piece)
                      for piece in pieces)
    whole = FrameDecoder()
    expected = [(r.air_temperature_c, r.pavement_temperature_c)
                for r in whole.feed(stream, 0.0)]
    split = FrameDecoder()
    bounds = [0, *sorted(cut % (len(stream) + 1) for cut in cuts), len(stream)]
    got = [(r.air_temperature_c, r.pavement_temperature_c)
           for start, stop in itertools.pairwise(bounds)
           for r in split.feed(stream[start:stop], 0.0)]
    assert got == expected
    assert asdict(split.counters) == asdict(whole.counters)
    assert split.buffered_bytes == whole.buffered_bytes <= FRAME_LENGTH * 2

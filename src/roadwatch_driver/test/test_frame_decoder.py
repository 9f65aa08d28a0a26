"""Tests of the streaming RoadWatch frame decoder (report §3.1) on hand-built frames."""

from dataclasses import asdict
import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
import yaml

from roadwatch_driver.errors import ConfigError
from roadwatch_driver.frame_decoder import DecoderCounters, FrameDecoder, Reading
from roadwatch_driver.frame_encoder import encode_counts
from roadwatch_driver.frame_layout import DEFAULT_LAYOUT, FrameLayout


def f_to_c(temperature_f: float) -> float:
    return (temperature_f - 32.0) * 5.0 / 9.0


# Default layout frames; checksums computed by hand (XOR of the 8 ASCII payload digits).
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
    assert reading.extra_fields == ()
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


def test_reset_counts_a_pending_frame_as_truncated() -> None:
    decoder = FrameDecoder()
    decoder.feed(b'$0140', 0.0)
    assert decoder.buffered_bytes == 5
    decoder.reset()
    assert decoder.buffered_bytes == 0
    assert decoder.feed(b'0091*0D\r\n' + FRAME_32_0_AND_14_5, 0.0)[0].air_temperature_c == 0.0
    assert decoder.counters == DecoderCounters(frames_ok=1, truncated=1, discarded_bytes=9)


def test_invalid_max_frame_bytes() -> None:
    with pytest.raises(ConfigError, match='max_frame_bytes'):
        FrameDecoder(max_frame_bytes=13)


ALTERNATIVE_FIRMWARE_YAML = """
start_marker: "\\x02"
terminator: "\\x03"
checksum_kind: sum8
checksum_position: prefix
checksum_separator: ":"
fields:
  - {name: pavement_temperature, hex_digits: 3, signed: false, scale: 0.5, offset: -100.0,
     unit: degC, valid_min: -60.0, valid_max: 80.0}
  - {name: status, hex_digits: 2, signed: false, unit: none}
  - {name: air_temperature, hex_digits: 4, signed: true, scale: 0.01, unit: C}
"""


def test_layout_from_yaml_with_other_order_scale_and_checksum_decodes() -> None:
    layout = FrameLayout.from_dict(yaml.safe_load(ALTERNATIVE_FIRMWARE_YAML))
    # pavement -12.5 degC -> (−12.5 + 100) / 0.5 = 175 = 0x0AF; status 0x5A;
    # air −3.27 degC -> −327 counts = 0xFEB9 in 16-bit two's complement.
    payload = b'0AF5AFEB9'
    checksum = f'{sum(payload) & 0xFF:02X}'.encode()
    frame = b'\x02' + checksum + b':' + payload + b'\x03'
    decoder = FrameDecoder(layout)
    (reading,) = decoder.feed(b'\x03junk' + frame[:6], 1.0) + decoder.feed(frame[6:], 2.0)
    assert reading.pavement_temperature_c == pytest.approx(-12.5, abs=1e-12)
    assert reading.air_temperature_c == pytest.approx(-3.27, abs=1e-12)
    assert reading.extra_fields == (('status', 90.0),)
    assert reading.receive_time_s == 2.0
    assert FrameDecoder().feed(frame, 0.0) == []           # the default layout rejects it
    bad = b'\x02' + checksum + b':' + b'0AF5AFEB8' + b'\x03'
    assert decoder.feed(bad, 3.0) == []
    assert decoder.counters == DecoderCounters(frames_ok=1, bad_checksum=1, discarded_bytes=5)


def test_reordered_fields_with_other_scale_from_parameters() -> None:
    parameters = DEFAULT_LAYOUT.to_parameters() | {
        'field_order': ['pavement_temperature', 'air_temperature'],
        'fields.air_temperature.scale': 0.5, 'fields.air_temperature.offset': -40.0,
        'fields.pavement_temperature.unit': 'degC', 'fields.pavement_temperature.scale': 0.01,
        'checksum_kind': 'sum8', 'checksum_separator': '', 'start_marker': '#',
        'terminator': '\\n',
    }
    layout = FrameLayout.from_parameters(parameters)
    # pavement −12.34 degC -> −1234 = 0xFB2E; air 10.0 degF -> (10 + 40) / 0.5 = 100 = 0x0064.
    payload = b'FB2E0064'
    frame = b'#' + payload + f'{sum(payload) & 0xFF:02X}'.encode() + b'\n'
    (reading,) = FrameDecoder(layout).feed(frame, 0.0)
    assert reading.pavement_temperature_c == pytest.approx(-12.34, abs=1e-12)
    assert reading.air_temperature_c == pytest.approx(f_to_c(10.0), abs=1e-12)


TERMINATED_LINES = FrameLayout.from_dict({
    'start_marker': '', 'terminator': '\r\n', 'checksum_kind': 'none',
    'checksum_separator': '', 'fields': DEFAULT_LAYOUT.to_dict()['fields'],
    'field_order': ['air_temperature', 'pavement_temperature'],
})


def test_layout_without_start_marker_uses_terminated_lines() -> None:
    decoder = FrameDecoder(TERMINATED_LINES)
    assert decoder.max_frame_bytes == 20
    stream = b'01400091\r\n\r\nzz\r\n' + b'x' * 30 + b'\r\nFFD8FF24\r\n0140'
    readings = [r for i in range(0, len(stream), 3)
                for r in decoder.feed(stream[i:i + 3], float(i))]
    assert [(r.air_temperature_c, r.pavement_temperature_c) for r in readings] == [
        pytest.approx((0.0, f_to_c(14.5)), abs=1e-12), pytest.approx((-20.0, -30.0), abs=1e-12)]
    assert decoder.counters == DecoderCounters(frames_ok=2, bad_length=1, overflow=1,
                                               discarded_bytes=2 + 32)
    decoder.reset()
    assert decoder.counters.truncated == 1


MULTI_BYTE_MARKERS = FrameLayout.from_dict(
    DEFAULT_LAYOUT.to_dict() | {'start_marker': '@@', 'checksum_kind': 'sum8',
                                'checksum_separator': '', 'terminator': '\r\n'})


def test_multi_byte_marker_split_between_reads() -> None:
    decoder = FrameDecoder(MULTI_BYTE_MARKERS)
    frame = encode_counts(MULTI_BYTE_MARKERS, {'air_temperature': 320,
                                               'pavement_temperature': 145})
    # sum8 of the ASCII payload '01400091': 0x18F mod 256 -> '8F'
    assert frame == b'@@014000918F\r\n'
    assert decoder.feed(b'x@', 0.0) == [] and decoder.buffered_bytes == 1
    (reading,) = decoder.feed(frame[1:], 1.0)
    assert reading.pavement_temperature_c == pytest.approx(f_to_c(14.5), abs=1e-12)
    assert decoder.counters == DecoderCounters(frames_ok=1, discarded_bytes=1)


PIECES = st.lists(st.one_of(
    st.tuples(st.integers(-600, 1400), st.integers(-600, 1800)),
    st.binary(max_size=40),
    st.sampled_from([b'$', b'@', b'@@', b'\r\n', b'*', b'$0140', b'0091*0D\r\n', b'\r', b'\n']),
), max_size=30)


@settings(max_examples=300, deadline=None)
@given(pieces=PIECES, cuts=st.lists(st.integers(0, 2000), max_size=20),
       layout=st.sampled_from([DEFAULT_LAYOUT, TERMINATED_LINES, MULTI_BYTE_MARKERS]))
def test_output_does_not_depend_on_how_the_stream_is_split(
        pieces: list[bytes | tuple[int, int]], cuts: list[int], layout: FrameLayout) -> None:
    stream = b''.join(
        piece if isinstance(piece, bytes) else encode_counts(
            layout, {'air_temperature': piece[0], 'pavement_temperature': piece[1]})
        for piece in pieces)
    whole = FrameDecoder(layout)
    expected = [(r.air_temperature_c, r.pavement_temperature_c)
                for r in whole.feed(stream, 0.0)]
    split = FrameDecoder(layout)
    bounds = [0, *sorted(cut % (len(stream) + 1) for cut in cuts), len(stream)]
    got = [(r.air_temperature_c, r.pavement_temperature_c)
           for start, stop in itertools.pairwise(bounds)
           for r in split.feed(stream[start:stop], 0.0)]
    assert got == expected
    assert asdict(split.counters) == asdict(whole.counters)
    assert split.buffered_bytes == whole.buffered_bytes <= layout.frame_length * 2

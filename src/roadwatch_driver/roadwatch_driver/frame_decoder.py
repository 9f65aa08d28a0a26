"""Streaming decoder of RoadWatch hex frames read from RS-232 (report §3.1).

``FrameDecoder.feed`` accepts whatever chunks the serial port returns and yields one
``Reading`` per valid frame. Every rejected frame is counted under exactly one error kind
in ``DecoderCounters``; no input bytes make ``feed`` raise. The outcome depends only on
the byte stream, never on how it is split into chunks: a frame is searched within a
window of ``max_frame_bytes`` from its start marker, and the decision for a window is
made only once the window is complete (or holds a terminator or a new start marker).
"""

from dataclasses import dataclass, fields

from .checksum import compute_checksum
from .errors import ConfigError
from .frame_layout import (
    AIR_TEMPERATURE,
    DEFAULT_LAYOUT,
    HEX_DIGIT_BYTES,
    PAVEMENT_TEMPERATURE,
    FrameLayout,
)


@dataclass(frozen=True)
class Reading:
    """One decoded frame; temperatures in °C, ``receive_time_s`` as passed to ``feed``.

    ``extra_fields`` holds the layout's other fields as ``(name, value)`` in frame order.
    """

    air_temperature_c: float
    pavement_temperature_c: float
    receive_time_s: float
    extra_fields: tuple[tuple[str, float], ...] = ()


@dataclass
class DecoderCounters:
    """Frames accepted and rejected, by reason.

    ``truncated``: a frame cut short by a new start marker (or pending at ``reset``);
    ``bad_length``: terminator found but the body has the wrong length;
    ``bad_separator``: right length, checksum separator missing;
    ``non_hex``: a payload/checksum character is not a hex digit;
    ``bad_checksum``: checksum mismatch; ``out_of_range``: a field outside its valid range;
    ``overflow``: no terminator within ``max_frame_bytes`` of the start;
    ``discarded_bytes``: bytes outside any frame (garbage between frames, blank lines).
    """

    frames_ok: int = 0
    bad_checksum: int = 0
    truncated: int = 0
    non_hex: int = 0
    bad_length: int = 0
    bad_separator: int = 0
    out_of_range: int = 0
    overflow: int = 0
    discarded_bytes: int = 0

    @property
    def frames_rejected(self) -> int:
        """Sum of all frame error kinds (``discarded_bytes`` is not a frame count)."""
        return sum(getattr(self, f.name) for f in fields(self)
                   if f.name not in ("frames_ok", "discarded_bytes"))


class FrameDecoder:
    """Table-driven streaming decoder for one ``FrameLayout``."""

    def __init__(self, layout: FrameLayout = DEFAULT_LAYOUT,
                 max_frame_bytes: int | None = None) -> None:
        if max_frame_bytes is None:
            max_frame_bytes = 2 * layout.frame_length
        if isinstance(max_frame_bytes, bool) or not isinstance(max_frame_bytes, int) \
                or max_frame_bytes < layout.frame_length:
            raise ConfigError(f"max_frame_bytes must be an integer >= the frame length "
                              f"{layout.frame_length}, got {max_frame_bytes!r}")
        self.layout = layout
        self.max_frame_bytes = max_frame_bytes
        self.counters = DecoderCounters()
        self._buffer = bytearray()
        self._skip_to_terminator = False
        self._marker = layout.start_marker
        self._terminator = layout.terminator
        self._separator = layout.checksum_separator
        self._payload_slice = layout.payload_slice
        self._checksum_slice = layout.checksum_slice
        self._separator_slice = layout.separator_slice
        self._field_slices = layout.field_slices

    @property
    def buffered_bytes(self) -> int:
        """Bytes held while waiting for the rest of a frame (at most ``max_frame_bytes``)."""
        return len(self._buffer)

    def feed(self, data: bytes, receive_time_s: float) -> list[Reading]:
        """Decode ``data`` appended to the stream; readings are stamped ``receive_time_s``.

        A frame split across reads carries the stamp of the read that completed it.
        """
        self._buffer += data
        readings: list[Reading] = []
        if self._marker:
            consumed = self._scan_with_marker(receive_time_s, readings)
        else:
            consumed = self._scan_terminated_lines(receive_time_s, readings)
        del self._buffer[:consumed]
        return readings

    def reset(self) -> None:
        """Drop buffered bytes (e.g. after a reconnect); a pending frame counts truncated."""
        if self._buffer and not self._skip_to_terminator and (
                not self._marker or self._buffer.startswith(self._marker)):
            self.counters.truncated += 1
        else:
            self.counters.discarded_bytes += len(self._buffer)
        self._buffer.clear()
        self._skip_to_terminator = False

    def _scan_with_marker(self, stamp: float, readings: list[Reading]) -> int:
        """Scan frames that begin with the start marker; return the bytes consumed."""
        buffer, marker, terminator = self._buffer, self._marker, self._terminator
        position = 0
        while True:
            start = buffer.find(marker, position)
            if start < 0:
                keep_from = max(position, len(buffer) - len(marker) + 1)
                self.counters.discarded_bytes += keep_from - position
                return keep_from
            self.counters.discarded_bytes += start - position
            body_start = start + len(marker)
            window_end = start + self.max_frame_bytes
            end = buffer.find(terminator, body_start, window_end)
            next_start = buffer.find(marker, body_start, window_end if end < 0 else end)
            if next_start >= 0:
                self.counters.truncated += 1
                position = next_start
            elif end >= 0:
                self._decode_body(bytes(buffer[body_start:end]), stamp, readings)
                position = end + len(terminator)
            elif len(buffer) >= window_end:
                self.counters.overflow += 1
                position = body_start
            else:
                return start

    def _scan_terminated_lines(self, stamp: float, readings: list[Reading]) -> int:
        """Scan frames delimited by the terminator only (layout without a start marker)."""
        buffer, terminator = self._buffer, self._terminator
        position = 0
        while position < len(buffer):
            if self._skip_to_terminator:
                end = buffer.find(terminator, position)
                if end < 0:
                    keep_from = max(position, len(buffer) - len(terminator) + 1)
                    self.counters.discarded_bytes += keep_from - position
                    return keep_from
                self.counters.discarded_bytes += end + len(terminator) - position
                self._skip_to_terminator = False
                position = end + len(terminator)
                continue
            window_end = position + self.max_frame_bytes
            end = buffer.find(terminator, position, window_end)
            if end == position:
                self.counters.discarded_bytes += len(terminator)
            elif end > position:
                self._decode_body(bytes(buffer[position:end]), stamp, readings)
            elif len(buffer) >= window_end:
                self.counters.overflow += 1
                self._skip_to_terminator = True
                continue
            else:
                return position
            position = end + len(terminator)
        return position

    def _decode_body(self, body: bytes, stamp: float, readings: list[Reading]) -> None:
        """Validate one frame body (between marker and terminator) and decode its fields."""
        counters, layout = self.counters, self.layout
        if len(body) != layout.body_length:
            counters.bad_length += 1
            return
        if body[self._separator_slice] != self._separator:
            counters.bad_separator += 1
            return
        payload = body[self._payload_slice]
        checksum_text = body[self._checksum_slice]
        if (payload + checksum_text).translate(None, HEX_DIGIT_BYTES):
            counters.non_hex += 1
            return
        if checksum_text and int(checksum_text, 16) != compute_checksum(
                layout.checksum_kind, payload):
            counters.bad_checksum += 1
            return
        values: dict[str, float] = {}
        for spec, where in self._field_slices:
            value = spec.value_in_unit(spec.counts_from_raw(int(payload[where], 16)))
            if not spec.in_valid_range(value):
                counters.out_of_range += 1
                return
            values[spec.name] = spec.internal_value(value)
        counters.frames_ok += 1
        air = values.pop(AIR_TEMPERATURE)
        pavement = values.pop(PAVEMENT_TEMPERATURE)
        readings.append(Reading(air, pavement, stamp, tuple(values.items())))

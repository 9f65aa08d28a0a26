"""Table-driven layout of the RoadWatch hex frame (report §3.1).

Report §3.1 only says that the RoadWatch RS-232 port sends "a hexadecimally encoded
character string that contains the air temperature and the pavement temperature".
No public specification exists, so the frame is described by a ``FrameLayout``:
start marker, fixed-width hex fields (two's complement or unsigned, scale, offset,
unit, plausibility range), an 8-bit checksum and a terminator. Another firmware's frame
is a different dict/YAML/ROS-parameter set, not different code. ``DEFAULT_LAYOUT`` is
the frame documented in this package's README.
"""

import codecs
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import math
from typing import Any

from .checksum import CHECKSUM_HEX_DIGITS
from .errors import LayoutError, UnitError
from .temperature_units import FAHRENHEIT, parse_temperature_unit, to_celsius

AIR_TEMPERATURE = "air_temperature"
PAVEMENT_TEMPERATURE = "pavement_temperature"
REQUIRED_FIELDS = (AIR_TEMPERATURE, PAVEMENT_TEMPERATURE)

#: Unit of a field that is not a temperature (e.g. a status word): no conversion.
NO_UNIT = "none"
CHECKSUM_SUFFIX = "suffix"
CHECKSUM_PREFIX = "prefix"
CHECKSUM_POSITIONS = (CHECKSUM_SUFFIX, CHECKSUM_PREFIX)
ENCODING_ASCII = "ascii"
HEX_DIGIT_BYTES = b"0123456789abcdefABCDEF"
MAX_FIELD_HEX_DIGITS = 16

_FIELD_KEYS = (
    "name", "hex_digits", "signed", "scale", "offset", "unit", "valid_min", "valid_max"
)
_LAYOUT_KEYS = (
    "start_marker", "terminator", "encoding", "checksum_kind", "checksum_position",
    "checksum_separator", "field_order", "fields",
)


def _as_int(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise LayoutError(f"{what} must be an integer, got {value!r}")
    return value


def _as_float(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise LayoutError(f"{what} must be a number, got {value!r}")
    return float(value)


def _as_bool(value: Any, what: str) -> bool:
    if not isinstance(value, bool):
        raise LayoutError(f"{what} must be true or false, got {value!r}")
    return value


def _as_str(value: Any, what: str) -> str:
    if not isinstance(value, str):
        raise LayoutError(f"{what} must be a string, got {value!r}")
    return value


def _marker_bytes(value: Any, what: str) -> bytes:
    """ASCII bytes of a marker; C-style escapes (``\\r``, ``\\x02``) are decoded."""
    text = _as_str(value, what)
    if "\\" in text:
        try:
            text = codecs.decode(text, "unicode_escape")
        except UnicodeDecodeError as exc:
            raise LayoutError(f"{what} has an invalid escape sequence: {value!r}") from exc
    try:
        return text.encode("ascii")
    except UnicodeEncodeError as exc:
        raise LayoutError(f"{what} must be ASCII, got {value!r}") from exc


def _reject_unknown_keys(mapping: Mapping[str, Any], allowed: Sequence[str], what: str) -> None:
    unknown = sorted(set(mapping) - set(allowed))
    if unknown:
        raise LayoutError(f"unknown {what} key(s) {unknown}; allowed: {list(allowed)}")


@dataclass(frozen=True)
class FieldSpec:
    """One fixed-width hex field: ``value [unit] = counts * scale + offset``.

    ``counts`` is the field's hex digits read as unsigned, or as two's complement when
    ``signed``. ``valid_min``/``valid_max`` bound the value in the field's own ``unit``;
    temperatures are reported in °C (REP-103), other fields (``unit: none``) unchanged.
    """

    name: str
    hex_digits: int
    signed: bool = True
    scale: float = 1.0
    offset: float = 0.0
    unit: str = FAHRENHEIT
    valid_min: float = -math.inf
    valid_max: float = math.inf

    def __post_init__(self) -> None:
        what = f"field {self.name!r}"
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise LayoutError(f"{what}: name must be an identifier-like string")
        digits = _as_int(self.hex_digits, f"{what}: hex_digits")
        if not 1 <= digits <= MAX_FIELD_HEX_DIGITS:
            raise LayoutError(f"{what}: hex_digits must be 1..{MAX_FIELD_HEX_DIGITS}")
        _as_bool(self.signed, f"{what}: signed")
        scale = _as_float(self.scale, f"{what}: scale")
        if not math.isfinite(scale) or scale == 0.0:
            raise LayoutError(f"{what}: scale must be finite and non-zero, got {scale}")
        if not math.isfinite(_as_float(self.offset, f"{what}: offset")):
            raise LayoutError(f"{what}: offset must be finite")
        low = _as_float(self.valid_min, f"{what}: valid_min")
        high = _as_float(self.valid_max, f"{what}: valid_max")
        if math.isnan(low) or math.isnan(high) or not low < high:
            raise LayoutError(f"{what}: need valid_min < valid_max, got {low} and {high}")
        unit = str(self.unit).strip()
        if unit.lower() in (NO_UNIT, ""):
            unit = NO_UNIT
        else:
            try:
                unit = parse_temperature_unit(unit)
            except UnitError as exc:
                raise LayoutError(f"{what}: {exc}") from exc
        for attribute, value in (("scale", scale), ("offset", float(self.offset)),
                                 ("valid_min", low), ("valid_max", high), ("unit", unit)):
            object.__setattr__(self, attribute, value)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], name: str | None = None) -> "FieldSpec":
        """Build from ``{hex_digits, signed, scale, offset, unit, valid_min, valid_max}``."""
        if not isinstance(data, Mapping):
            raise LayoutError(f"field {name!r} must be a mapping, got {data!r}")
        _reject_unknown_keys(data, _FIELD_KEYS, f"field {name or data.get('name')!r}")
        values = dict(data)
        if name is not None and values.setdefault("name", name) != name:
            raise LayoutError(f"field {name!r} has a conflicting name {values['name']!r}")
        if "name" not in values or "hex_digits" not in values:
            raise LayoutError(f"field {values.get('name')!r} needs 'name' and 'hex_digits'")
        return cls(**values)

    def to_dict(self) -> dict[str, Any]:
        """Mapping form (without ``name``); infinite valid limits are left out."""
        data: dict[str, Any] = {
            "hex_digits": self.hex_digits, "signed": self.signed, "scale": self.scale,
            "offset": self.offset, "unit": self.unit,
        }
        if math.isfinite(self.valid_min):
            data["valid_min"] = self.valid_min
        if math.isfinite(self.valid_max):
            data["valid_max"] = self.valid_max
        return data

    @property
    def is_temperature(self) -> bool:
        return self.unit != NO_UNIT

    @property
    def min_counts(self) -> int:
        return -(1 << (4 * self.hex_digits - 1)) if self.signed else 0

    @property
    def max_counts(self) -> int:
        bits = 4 * self.hex_digits
        return (1 << (bits - 1)) - 1 if self.signed else (1 << bits) - 1

    def counts_from_raw(self, raw: int) -> int:
        """Interpret the unsigned hex number ``raw`` (two's complement if ``signed``)."""
        bits = 4 * self.hex_digits
        if self.signed and raw >> (bits - 1):
            return raw - (1 << bits)
        return raw

    def raw_from_counts(self, counts: int) -> int:
        """Unsigned hex number that carries ``counts`` (inverse of ``counts_from_raw``)."""
        return counts & ((1 << (4 * self.hex_digits)) - 1)

    def value_in_unit(self, counts: int) -> float:
        """Value in the field's own unit: ``counts * scale + offset``."""
        return counts * self.scale + self.offset

    def in_valid_range(self, value_in_unit: float) -> bool:
        return self.valid_min <= value_in_unit <= self.valid_max

    def internal_value(self, value_in_unit: float) -> float:
        """Value reported by the decoder: °C for temperatures, unchanged otherwise."""
        if self.is_temperature:
            return to_celsius(value_in_unit, self.unit)
        return value_in_unit


@dataclass(frozen=True)
class FrameLayout:
    """Frame = ``start_marker`` + body + ``terminator``, body being, for checksum position

    ``suffix``: payload + separator + checksum; ``prefix``: checksum + separator + payload.
    The payload is the fields' hex digits in order; the checksum (2 hex digits for xor8 and
    sum8, none for ``none``) covers the payload's ASCII characters only.
    """

    start_marker: bytes
    terminator: bytes
    fields: tuple[FieldSpec, ...]
    checksum_kind: str
    checksum_position: str = CHECKSUM_SUFFIX
    checksum_separator: bytes = b""
    encoding: str = ENCODING_ASCII

    def __post_init__(self) -> None:
        self._validate_framing()
        self._validate_fields()

    def _validate_framing(self) -> None:
        framing = {"start_marker": self.start_marker, "terminator": self.terminator,
                   "checksum_separator": self.checksum_separator}
        for what, marker in framing.items():
            if not isinstance(marker, bytes):
                raise LayoutError(f"{what} must be bytes, got {marker!r}")
            if any(byte >= 0x80 for byte in marker):
                raise LayoutError(f"{what} must be ASCII, got {marker!r}")
            if set(marker) & set(HEX_DIGIT_BYTES):
                raise LayoutError(f"{what} must not contain hex digits, got {marker!r}")
        if not self.terminator:
            raise LayoutError("terminator must not be empty")
        names = list(framing)
        for index, first in enumerate(names):
            for second in names[index + 1:]:
                if set(framing[first]) & set(framing[second]):
                    raise LayoutError(f"{first} and {second} must not share characters")
        if self.encoding != ENCODING_ASCII:
            raise LayoutError(f"encoding must be {ENCODING_ASCII!r}, got {self.encoding!r}")
        if self.checksum_kind not in CHECKSUM_HEX_DIGITS:
            raise LayoutError(f"checksum_kind must be one of {list(CHECKSUM_HEX_DIGITS)}, "
                              f"got {self.checksum_kind!r}")
        if self.checksum_position not in CHECKSUM_POSITIONS:
            raise LayoutError(f"checksum_position must be one of {list(CHECKSUM_POSITIONS)}, "
                              f"got {self.checksum_position!r}")
        if self.checksum_digits == 0 and self.checksum_separator:
            raise LayoutError("checksum_separator must be empty when checksum_kind is 'none'")

    def _validate_fields(self) -> None:
        if not isinstance(self.fields, tuple) or not self.fields:
            raise LayoutError("fields must be a non-empty tuple of FieldSpec")
        if not all(isinstance(spec, FieldSpec) for spec in self.fields):
            raise LayoutError("fields must contain FieldSpec instances only")
        names = [spec.name for spec in self.fields]
        duplicates = sorted({name for name in names if names.count(name) > 1})
        if duplicates:
            raise LayoutError(f"duplicate field name(s) {duplicates}")
        for required in REQUIRED_FIELDS:
            if required not in names:
                raise LayoutError(f"layout needs a field named {required!r}")
            if not self.field(required).is_temperature:
                raise LayoutError(f"field {required!r} needs a temperature unit (degF/degC)")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "FrameLayout":
        """Build from a nested mapping (YAML). Missing framing keys take the defaults.

        ``fields`` is either a list of field mappings each with a ``name`` (list order is
        frame order), or a mapping name -> field mapping with ``field_order`` listing the
        names in frame order (the form ROS 2 parameters can express).
        """
        if not isinstance(data, Mapping):
            raise LayoutError(f"layout must be a mapping, got {type(data).__name__}")
        _reject_unknown_keys(data, _LAYOUT_KEYS, "layout")
        if "fields" not in data:
            raise LayoutError("layout needs 'fields'")
        defaults = DEFAULT_LAYOUT
        return cls(
            start_marker=_marker_bytes(
                data.get("start_marker", defaults.start_marker.decode()), "start_marker"),
            terminator=_marker_bytes(
                data.get("terminator", defaults.terminator.decode()), "terminator"),
            fields=_fields_from_data(data["fields"], data.get("field_order")),
            checksum_kind=_as_str(
                data.get("checksum_kind", defaults.checksum_kind), "checksum_kind"),
            checksum_position=_as_str(
                data.get("checksum_position", defaults.checksum_position),
                "checksum_position"),
            checksum_separator=_marker_bytes(
                data.get("checksum_separator", defaults.checksum_separator.decode()),
                "checksum_separator"),
            encoding=_as_str(data.get("encoding", ENCODING_ASCII), "encoding").lower(),
        )

    @classmethod
    def from_parameters(cls, parameters: Mapping[str, Any]) -> "FrameLayout":
        """Build from flat dotted names (``fields.air_temperature.scale``), as ROS 2 gives."""
        nested: dict[str, Any] = {}
        for key in sorted(parameters):
            node = nested
            *parents, leaf = str(key).split(".")
            for part in parents:
                child = node.setdefault(part, {})
                if not isinstance(child, dict):
                    raise LayoutError(f"parameter {key!r} conflicts with {part!r}")
                node = child
            if leaf in node:
                raise LayoutError(f"parameter {key!r} conflicts with a nested parameter")
            node[leaf] = parameters[key]
        return cls.from_dict(nested)

    def to_dict(self) -> dict[str, Any]:
        """Nested mapping form; ``FrameLayout.from_dict(layout.to_dict()) == layout``."""
        return {
            "start_marker": self.start_marker.decode(),
            "terminator": self.terminator.decode(),
            "encoding": self.encoding,
            "checksum_kind": self.checksum_kind,
            "checksum_position": self.checksum_position,
            "checksum_separator": self.checksum_separator.decode(),
            "field_order": [spec.name for spec in self.fields],
            "fields": {spec.name: spec.to_dict() for spec in self.fields},
        }

    def to_parameters(self) -> dict[str, Any]:
        """Flat dotted-name form, e.g. to declare ROS 2 parameters with these defaults."""
        flat = {key: value for key, value in self.to_dict().items() if key != "fields"}
        for spec in self.fields:
            for key, value in spec.to_dict().items():
                flat[f"fields.{spec.name}.{key}"] = value
        return flat

    def field(self, name: str) -> FieldSpec:
        for spec in self.fields:
            if spec.name == name:
                return spec
        raise KeyError(name)

    @property
    def checksum_digits(self) -> int:
        return CHECKSUM_HEX_DIGITS[self.checksum_kind]

    @property
    def payload_digits(self) -> int:
        return sum(spec.hex_digits for spec in self.fields)

    @property
    def body_length(self) -> int:
        """Bytes between start marker and terminator."""
        return self.payload_digits + len(self.checksum_separator) + self.checksum_digits

    @property
    def frame_length(self) -> int:
        return len(self.start_marker) + self.body_length + len(self.terminator)

    @property
    def payload_slice(self) -> slice:
        """Where the payload sits inside the body."""
        if self.checksum_position == CHECKSUM_SUFFIX:
            return slice(0, self.payload_digits)
        start = self.checksum_digits + len(self.checksum_separator)
        return slice(start, start + self.payload_digits)

    @property
    def checksum_slice(self) -> slice:
        """Where the checksum digits sit inside the body (empty for ``none``)."""
        if self.checksum_position == CHECKSUM_SUFFIX:
            start = self.payload_digits + len(self.checksum_separator)
            return slice(start, start + self.checksum_digits)
        return slice(0, self.checksum_digits)

    @property
    def separator_slice(self) -> slice:
        """Where the checksum separator sits inside the body."""
        if self.checksum_position == CHECKSUM_SUFFIX:
            start = self.payload_digits
        else:
            start = self.checksum_digits
        return slice(start, start + len(self.checksum_separator))

    @property
    def field_slices(self) -> tuple[tuple[FieldSpec, slice], ...]:
        """Each field with its slice inside the payload."""
        result = []
        start = 0
        for spec in self.fields:
            result.append((spec, slice(start, start + spec.hex_digits)))
            start += spec.hex_digits
        return tuple(result)


def _fields_from_data(fields: Any, field_order: Any) -> tuple[FieldSpec, ...]:
    if isinstance(fields, Mapping):
        if field_order is None:
            raise LayoutError("'fields' given as a mapping needs 'field_order'")
        if isinstance(field_order, str) or not isinstance(field_order, Sequence):
            raise LayoutError(f"field_order must be a list of names, got {field_order!r}")
        order = [_as_str(name, "field_order entry") for name in field_order]
        missing = [name for name in order if name not in fields]
        unlisted = sorted(set(fields) - set(order))
        if missing or unlisted:
            raise LayoutError(f"field_order and fields disagree: not defined {missing}, "
                              f"not listed in field_order {unlisted}")
        return tuple(FieldSpec.from_dict(fields[name], name) for name in order)
    if isinstance(fields, Sequence) and not isinstance(fields, str):
        specs = tuple(FieldSpec.from_dict(item) for item in fields)
        if field_order is not None and list(field_order) != [s.name for s in specs]:
            raise LayoutError("field_order disagrees with the order of the 'fields' list")
        return specs
    raise LayoutError(f"fields must be a list or a mapping, got {fields!r}")


#: The frame defined by this package (README.md): ``$AAAAPPPP*CC\r\n``.
DEFAULT_LAYOUT = FrameLayout(
    start_marker=b"$",
    terminator=b"\r\n",
    fields=(
        FieldSpec(AIR_TEMPERATURE, 4, signed=True, scale=0.1, offset=0.0, unit=FAHRENHEIT,
                  valid_min=-60.0, valid_max=140.0),
        FieldSpec(PAVEMENT_TEMPERATURE, 4, signed=True, scale=0.1, offset=0.0,
                  unit=FAHRENHEIT, valid_min=-60.0, valid_max=180.0),
    ),
    checksum_kind="xor8",
    checksum_position=CHECKSUM_SUFFIX,
    checksum_separator=b"*",
)

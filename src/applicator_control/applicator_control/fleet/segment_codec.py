"""A treatment segment as the fleet shares it: a versioned JSON record under the key
`fleet/<agency>/<truck>/segments/<shift>/<seq>` (report §3.1–3.2 for the fields)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
import json
import math
import re

SCHEMA_VERSION = 1
"""Version of the JSON record; a reader refuses any other."""

NAME_PATTERN = re.compile(r'[A-Za-z0-9_.-]{1,64}')
"""An agency, truck or shift name: one Zenoh key chunk without wildcards or separators."""

_KEY = re.compile(r'fleet/([^/]+)/([^/]+)/segments/([^/]+)/([0-9]+)')


class FleetFormatError(ValueError):
    """A fleet key or record that does not follow the schema."""


@dataclass(frozen=True)
class FleetSegment:
    """One finished road segment of one truck; times in s since the epoch, SI units."""

    agency: str
    truck: str
    shift: str
    seq: int                        # per-truck sequence, strictly increasing
    segment_id: int                 # row id in the shift's GeoPackage
    start_time: float               # s since the epoch
    end_time: float
    start_distance: float           # m
    length: float                   # m
    speed: float                    # m/s
    latitude: tuple[float, ...]     # deg WGS 84, path; empty: no fix
    longitude: tuple[float, ...]
    mu_mean: float                  # NaN: no valid sample
    mu_min: float
    mu_valid_share: float
    decision: int                   # FrictionDecision.DECISION_*
    pavement_temperature: float     # degC; NaN: none fresh
    air_temperature: float
    applicator_on: bool
    time_on: float                  # s
    treated_length: float           # m
    material: str
    rate_lb_per_lane_mile: float
    material_placed: float          # lb
    flags: int                      # TreatmentSegment.FLAG_* bits

    @property
    def key(self) -> str:
        return segment_key(self.agency, self.truck, self.shift, self.seq)

    @property
    def midpoint(self) -> tuple[float, float] | None:
        """(lat, lon) of the middle vertex of the path, None without a fix."""
        if not self.latitude:
            return None
        i = len(self.latitude) // 2
        return self.latitude[i], self.longitude[i]


_FLOATS = {f.name for f in fields(FleetSegment) if f.type == 'float'}
_INTS = {'seq', 'segment_id', 'decision', 'flags'}
_STRS = {'agency', 'truck', 'shift', 'material'}


def check_name(what: str, name: str) -> str:
    """`name` if it is a valid key chunk, else FleetFormatError."""
    if not NAME_PATTERN.fullmatch(name):
        raise FleetFormatError(f'{what} {name!r} is not 1-64 characters of A-Z a-z 0-9 _ . -')
    return name


def segment_key(agency: str, truck: str, shift: str, seq: int) -> str:
    for what, name in (('agency', agency), ('truck', truck), ('shift', shift)):
        check_name(what, name)
    if seq < 0:
        raise FleetFormatError(f'sequence {seq} is negative')
    return f'fleet/{agency}/{truck}/segments/{shift}/{seq}'


def parse_key(key: str) -> tuple[str, str, str, int]:
    """(agency, truck, shift, seq) of a segment key."""
    match = _KEY.fullmatch(key)
    if match is None:
        raise FleetFormatError(f'{key!r} is not fleet/<agency>/<truck>/segments/<shift>/<seq>')
    return match[1], match[2], match[3], int(match[4])


def _json_float(x: float) -> float | None:
    return None if math.isnan(x) else x


def encode(segment: FleetSegment) -> bytes:
    """Compact JSON with the schema version; NaN is written as null."""
    record = asdict(segment)
    for name in _FLOATS:
        record[name] = _json_float(record[name])
    record['latitude'] = list(segment.latitude)
    record['longitude'] = list(segment.longitude)
    record['v'] = SCHEMA_VERSION
    return json.dumps(record, separators=(',', ':'), allow_nan=False).encode()


def decode(payload: bytes) -> FleetSegment:
    """The segment of an encoded record; FleetFormatError names what is wrong."""
    try:
        record = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise FleetFormatError(f'not a JSON record: {error}') from None
    if not isinstance(record, dict):
        raise FleetFormatError('not a JSON object')
    if record.get('v') != SCHEMA_VERSION:
        raise FleetFormatError(f'schema version {record.get("v")!r}, expected {SCHEMA_VERSION}')
    values = {}
    for f in fields(FleetSegment):
        if f.name not in record:
            raise FleetFormatError(f'field {f.name!r} is missing')
        values[f.name] = _field(f.name, record[f.name])
    if len(values['latitude']) != len(values['longitude']):
        raise FleetFormatError('latitude and longitude have different lengths')
    segment = FleetSegment(**values)
    segment_key(segment.agency, segment.truck, segment.shift, segment.seq)
    return segment


def _field(name: str, value: object) -> object:
    def bad() -> FleetFormatError:
        return FleetFormatError(f'field {name!r} has a bad value {value!r}')
    if name in _FLOATS:
        if value is None:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad()
        return float(value)
    if name in _INTS:
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad()
        return value
    if name in _STRS:
        if not isinstance(value, str):
            raise bad()
        return value
    if name == 'applicator_on':
        if not isinstance(value, bool):
            raise bad()
        return value
    # latitude, longitude
    if not isinstance(value, list) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
        raise bad()
    return tuple(float(x) for x in value)


def with_seq(segment: FleetSegment, seq: int) -> FleetSegment:
    return replace(segment, seq=seq)

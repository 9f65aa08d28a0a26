"""The district's map service on a Zenoh session: stores every segment a truck sends (its
queryable on `fleet/<agency>/*/segments/**` replies once the segment is in the database)
and answers `fleet/<agency>/map/near` with the segments within a radius of a point."""

from __future__ import annotations

from collections.abc import Callable
import json
import math
import threading
import time

from applicator_control.fleet.segment_codec import (
    FleetFormatError,
    FleetSegment,
    check_name,
    decode,
    encode,
    parse_key,
)
from applicator_control.fleet.segment_store import SegmentStore, StoreError
from applicator_control.fleet.uplink import DUPLICATE, STORED
from applicator_control.fleet.zenoh_config import MAP_QUERY

NEAR_LIMIT_M = 50_000.0
"""Largest radius a map query may ask for."""


def parse_near(parameters: str, now: float) -> tuple[float, float, float, float, float]:
    """(lat, lon, radius_m, newer_than, mu_below) of `lat=..;lon=..;radius_m=..;
    newer_than=..[;mu_below=..]` (newer_than in s since the epoch; negative: s before now)."""
    values = {}
    for part in filter(None, parameters.replace('&', ';').split(';')):
        name, _, value = part.partition('=')
        try:
            values[name] = float(value)
        except ValueError:
            raise FleetFormatError(f'parameter {name!r} is not a number: {value!r}') from None
    missing = [n for n in ('lat', 'lon', 'radius_m') if n not in values]
    if missing:
        raise FleetFormatError(f'missing parameters {missing}')
    lat, lon, radius = values['lat'], values['lon'], values['radius_m']
    if not (-90 <= lat <= 90 and -180 <= lon <= 180 and 0 < radius <= NEAR_LIMIT_M):
        raise FleetFormatError(f'lat {lat}, lon {lon} or radius_m {radius} out of range')
    newer = values.get('newer_than', -math.inf)
    if newer < 0:
        newer = now + newer
    return lat, lon, radius, newer, values.get('mu_below', math.inf)


class MapService:
    """Declares the ingest and map queryables on `session`; `store` must be thread-safe."""

    def __init__(self, session, store: SegmentStore, agency: str,
                 on_stored: Callable[[FleetSegment, float], None] | None = None) -> None:
        self.agency = check_name('agency', agency)
        self._store = store
        self._on_stored = on_stored or (lambda segment, received: None)
        self._lock = threading.Lock()
        self.stored = 0
        self.duplicates = 0
        self.refused = 0
        self.store_errors = 0
        self._queryables = [
            session.declare_queryable(f'fleet/{agency}/*/segments/**', self._on_segment),
            session.declare_queryable(MAP_QUERY.format(agency=agency), self._on_near),
        ]

    def _count(self, name: str) -> None:
        with self._lock:
            setattr(self, name, getattr(self, name) + 1)

    def _on_segment(self, query) -> None:
        key = str(query.key_expr)
        try:
            if query.payload is None:
                raise FleetFormatError('no segment in the query')
            segment = decode(query.payload.to_bytes())
            if parse_key(key) != (segment.agency, segment.truck, segment.shift, segment.seq):
                raise FleetFormatError(f'record of {segment.key} sent under {key}')
        except FleetFormatError as error:
            self._count('refused')
            query.reply_err(json.dumps({'error': str(error)}).encode())
            return
        try:
            new = self._store.add(segment)
        except StoreError as error:
            self._count('store_errors')
            query.reply_err(json.dumps({'error': str(error)}).encode())
            return
        self._count('stored' if new else 'duplicates')
        if new:
            self._on_stored(segment, time.time())
        query.reply(key, json.dumps({'status': STORED if new else DUPLICATE}).encode())

    def _on_near(self, query) -> None:
        try:
            lat, lon, radius, newer, mu_below = parse_near(str(query.parameters), time.time())
            found = [s for s in self._store.near(lat, lon, radius, newer)
                     if mu_below == math.inf or s.mu_mean < mu_below]
        except (FleetFormatError, StoreError) as error:
            query.reply_err(json.dumps({'error': str(error)}).encode())
            return
        query.reply(query.key_expr, b'[' + b','.join(encode(s) for s in found) + b']')

    def close(self) -> None:
        for q in self._queryables:
            q.undeclare()


def query_near(session, agency: str, lat: float, lon: float, radius_m: float,
               newer_than: float, mu_below: float | None = None,
               timeout_s: float = 2.0) -> list[FleetSegment] | None:
    """The map's segments near a point; None if the map service did not answer."""
    params = f'lat={lat!r};lon={lon!r};radius_m={radius_m!r};newer_than={newer_than!r}'
    if mu_below is not None:
        params += f';mu_below={mu_below!r}'
    for reply in session.get(f'{MAP_QUERY.format(agency=agency)}?{params}',
                             timeout=timeout_s):
        if reply.ok is not None:
            records = json.loads(reply.ok.payload.to_bytes())
            return [decode(json.dumps(r).encode()) for r in records]
    return None

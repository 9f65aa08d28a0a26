"""The truck's link to the district: drains the outbox in sequence order, one segment per
Zenoh query on its own key carrying the record; the district's reply that it stored the
segment is the acknowledgment. A segment stays queued until acknowledged, so a dropped
link, a restarted router or a database that is down lose nothing; the district stores
idempotently, so a segment sent twice (an acknowledgment lost) is stored once."""

from __future__ import annotations

from collections.abc import Callable
import json
import threading

import zenoh

from applicator_control.fleet.outbox import Outbox
from applicator_control.fleet.segment_codec import FleetSegment, encode

STORED = 'stored'
DUPLICATE = 'duplicate'


def deliver(session, segment: FleetSegment, timeout_s: float) -> bool:
    """Send one segment; True once the district replied that it holds it (False also when
    the session refuses the query, e.g. while it is being closed)."""
    try:
        replies = list(session.get(segment.key, payload=encode(segment), timeout=timeout_s))
    except zenoh.ZError:
        return False
    for reply in replies:
        if reply.ok is not None:
            try:
                status = json.loads(reply.ok.payload.to_bytes()).get('status')
            except (ValueError, AttributeError):
                continue
            if status in (STORED, DUPLICATE):
                return True
    return False


class Uplink:
    """A thread sending the outbox's backlog whenever the district answers."""

    def __init__(self, session, outbox: Outbox, *, ack_timeout_s: float = 2.0,
                 retry_s: float = 1.0, on_sent: Callable[[FleetSegment], None] | None = None,
                 ) -> None:
        self._session = session
        self._outbox = outbox
        self._ack_timeout_s = ack_timeout_s
        self._retry_s = retry_s
        self._on_sent = on_sent or (lambda segment: None)
        self._wake = threading.Event()
        self._stop = threading.Event()
        self.sent = 0
        self.failures = 0
        self.link_up = False
        self._thread = threading.Thread(target=self._run, name='fleet-uplink', daemon=True)

    def start(self) -> None:
        self._thread.start()

    def queue(self, segment: FleetSegment) -> FleetSegment:
        """Queue `segment` (numbered) and wake the sender."""
        numbered = self._outbox.put(segment)
        self._wake.set()
        return numbered

    def _run(self) -> None:
        while not self._stop.is_set():
            self._wake.clear()
            batch = self._outbox.pending(100)
            for segment in batch:
                if self._stop.is_set():
                    return
                if not deliver(self._session, segment, self._ack_timeout_s):
                    self.link_up = False
                    self.failures += 1
                    self._stop.wait(self._retry_s)
                    break
                self.link_up = True
                self._outbox.sent(segment.seq)
                self.sent += 1
                self._on_sent(segment)
            else:
                if len(batch) < 100:
                    self._wake.wait(self._retry_s)

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)

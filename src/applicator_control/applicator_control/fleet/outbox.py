"""The truck's on-disk queue of segments not yet confirmed stored by the district: SQLite,
one durable transaction per segment, the sequence assigned when queued."""

from __future__ import annotations

from pathlib import Path
import sqlite3
import threading
import time

from applicator_control.fleet.segment_codec import FleetSegment, decode, encode, with_seq


def durable_sqlite(path: Path | str, schema: str) -> sqlite3.Connection:
    """A connection in autocommit mode, WAL, a sync per commit; `schema` applied."""
    db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None)
    db.execute('PRAGMA journal_mode=WAL')
    db.execute('PRAGMA synchronous=FULL')
    db.executescript(schema)
    return db


_SCHEMA = """
CREATE TABLE IF NOT EXISTS outbox (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    queued_at REAL NOT NULL,
    record BLOB NOT NULL
)"""


class Outbox:
    """Queued segments in sequence order; safe to share between threads."""

    def __init__(self, path: Path | str) -> None:
        self._lock = threading.Lock()
        self._db = durable_sqlite(path, _SCHEMA)

    def put(self, segment: FleetSegment) -> FleetSegment:
        """Queue `segment` under the next sequence number and return it with that number."""
        with self._lock:
            self._db.execute('BEGIN IMMEDIATE')
            try:
                cur = self._db.execute('INSERT INTO outbox (queued_at, record) VALUES (?, ?)',
                                       (time.time(), b''))
                numbered = with_seq(segment, cur.lastrowid)
                self._db.execute('UPDATE outbox SET record = ? WHERE seq = ?',
                                 (encode(numbered), cur.lastrowid))
                self._db.execute('COMMIT')
            except BaseException:
                self._db.execute('ROLLBACK')
                raise
        return numbered

    def pending(self, limit: int = 100) -> list[FleetSegment]:
        """The oldest queued segments, in sequence order."""
        with self._lock:
            rows = self._db.execute('SELECT record FROM outbox ORDER BY seq LIMIT ?',
                                    (limit,)).fetchall()
        return [decode(r[0]) for r in rows]

    def sent(self, seq: int) -> None:
        """Forget `seq`: the district confirmed it stored."""
        with self._lock:
            self._db.execute('DELETE FROM outbox WHERE seq = ?', (seq,))

    def __len__(self) -> int:
        with self._lock:
            return self._db.execute('SELECT COUNT(*) FROM outbox').fetchone()[0]

    def close(self) -> None:
        with self._lock:
            self._db.close()

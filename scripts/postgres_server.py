"""A throw-away PostgreSQL server with PostGIS for the tests and the benchmark: initdb in a
temporary directory, pg_ctl on a free loopback port, stopped and removed at the end.
Run as root, it runs the server as the `postgres` user (initdb refuses root)."""

from __future__ import annotations

import os
from pathlib import Path
import pwd
import shutil
import socket
import subprocess
import tempfile

BIN = Path('/usr/lib/postgresql/15/bin')


class PostgresServer:
    """`with PostgresServer() as pg: pg.dsn`; `restart()` stops and starts the same data."""

    def __init__(self) -> None:
        if not (BIN / 'initdb').is_file():
            raise FileNotFoundError(f'{BIN}/initdb missing: apt-get install postgresql')
        self._dir = Path(tempfile.mkdtemp(prefix='fleet-pg-'))
        self.data = self._dir / 'data'
        with socket.socket() as s:
            s.bind(('127.0.0.1', 0))
            self.port = s.getsockname()[1]
        self.dsn = f'postgresql://postgres@127.0.0.1:{self.port}/postgres'
        self._user = None
        if os.geteuid() == 0:
            self._user = pwd.getpwnam('postgres')
            os.chown(self._dir, self._user.pw_uid, self._user.pw_gid)

    def _run(self, *argv: str) -> None:
        prefix = ['runuser', '-u', 'postgres', '--'] if self._user else []
        subprocess.run([*prefix, *argv], check=True, capture_output=True, timeout=120)

    def start(self) -> PostgresServer:
        if not self.data.exists():
            self._run(str(BIN / 'initdb'), '-D', str(self.data), '-U', 'postgres',
                      '--auth=trust', '-E', 'UTF8')
        self._run(str(BIN / 'pg_ctl'), '-D', str(self.data), '-l', str(self._dir / 'log'),
                  '-w', '-t', '60', '-o',
                  f"-c listen_addresses=127.0.0.1 -p {self.port} -k {self._dir} -c fsync=on",
                  'start')
        return self

    def stop(self) -> None:
        self._run(str(BIN / 'pg_ctl'), '-D', str(self.data), '-m', 'fast', '-w', 'stop')

    def restart(self) -> None:
        self.stop()
        self.start()

    def __enter__(self) -> PostgresServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        try:
            self.stop()
        finally:
            shutil.rmtree(self._dir, ignore_errors=True)

"""The district side in one object: a Zenoh router (or a client of an agency's router)
with the map service on it, over a segment store. Stop and start it again at will."""

from __future__ import annotations

from pathlib import Path
import socket

from applicator_control.fleet.map_service import MapService
from applicator_control.fleet.segment_store import SegmentStore
from applicator_control.fleet.zenoh_config import router_config, zenoh_config


def free_tcp_endpoint() -> str:
    """A Zenoh endpoint on a free loopback port."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return f'tcp/127.0.0.1:{s.getsockname()[1]}'


class District:
    """Router on `listen` (loopback by default) and the map service over `store`."""

    def __init__(self, store: SegmentStore, agency: str, listen: list[str],
                 credentials_file: Path | None = None, config: dict | None = None,
                 on_stored=None) -> None:
        self.store = store
        self.agency = agency
        self._config = config or router_config(listen, agency, credentials_file)
        self._on_stored = on_stored
        self.session = None
        self.service: MapService | None = None

    def start(self) -> District:
        import zenoh
        self.session = zenoh.open(zenoh_config(self._config))
        self.service = MapService(self.session, self.store, self.agency, self._on_stored)
        return self

    def stop(self) -> None:
        """Close the router: every truck's link drops."""
        if self.service is not None:
            self.service.close()
            self.session.close()
            self.service = self.session = None

    def __enter__(self) -> District:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

"""The district router with user/password authentication and the trucks' access-control
list: a truck stores its own segments and reads the map, and is refused another truck's
keys; an unknown user, a wrong password and a client without credentials are refused; the
process listens on the configured address only."""

from __future__ import annotations

import time

import psutil
import pytest
import zenoh

from applicator_control.fleet.district import District, free_tcp_endpoint
from applicator_control.fleet.map_service import query_near
from applicator_control.fleet.segment_store import SqliteStore
from applicator_control.fleet.uplink import deliver
from applicator_control.fleet.zenoh_config import client_config, zenoh_config

from fleet_helpers import fleet_segment
from node_processes import wait_until


@pytest.fixture
def secured(tmp_path):
    credentials = tmp_path / 'trucks.txt'
    credentials.write_text('# truck:password\nplow-7:snow-7-secret\nplow-9:snow-9-secret\n')
    endpoint = free_tcp_endpoint()
    store = SqliteStore(tmp_path / 'district.sqlite')
    with District(store, 'district', [endpoint], credentials) as district:
        sessions = []

        def client(user: str | None, password: str | None = None):
            sessions.append(zenoh.open(zenoh_config(client_config([endpoint], user,
                                                                  password))))
            return sessions[-1]
        yield district, endpoint, client
        for s in sessions:
            s.close()
    store.close()


def test_truck_writes_its_own_keys_only_and_reads_the_map(secured):
    district, _, client = secured
    plow7 = client('plow-7', 'snow-7-secret')
    own = fleet_segment('plow-7', 1, time.time())
    assert wait_until(lambda: deliver(plow7, own, 0.5), 10)
    assert not deliver(plow7, fleet_segment('plow-9', 1, time.time()), 2.0)
    found = query_near(plow7, 'district', own.latitude[0], own.longitude[0], 50.0, 0.0)
    assert [s.key for s in found] == [own.key]
    plow9 = client('plow-9', 'snow-9-secret')
    assert wait_until(lambda: deliver(plow9, fleet_segment('plow-9', 1, time.time()), 0.5),
                      10)
    assert [s.truck for s in district.store.segments()] == ['plow-7', 'plow-9']
    assert district.service.refused == 0      # the router dropped the forgery first


@pytest.mark.parametrize('user, password', [
    ('mallory', 'guess'), ('plow-7', 'wrong'), (None, None)])
def test_unknown_clients_are_refused(secured, user, password):
    district, _, client = secured
    intruder = client(user, password)
    segment = fleet_segment('plow-7', 1, time.time())
    deadline = time.monotonic() + 3.0
    while time.monotonic() < deadline:
        assert not deliver(intruder, segment, 0.5)
        assert query_near(intruder, 'district', 44.974, -93.234, 100.0, 0.0,
                          timeout_s=0.5) is None
    assert district.store.segments() == []


def test_listens_on_the_configured_address_only(secured):
    _, endpoint, client = secured
    client('plow-7', 'snow-7-secret')
    port = int(endpoint.rsplit(':', 1)[1])
    me = psutil.Process()
    listening = {(c.laddr.ip, c.laddr.port) for c in me.net_connections('tcp')
                 if c.status == psutil.CONN_LISTEN}
    assert listening == {('127.0.0.1', port)}
    udp = [c.laddr for c in me.net_connections('udp')]
    assert udp == []                          # no scouting

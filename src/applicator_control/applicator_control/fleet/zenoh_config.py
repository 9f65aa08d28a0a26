"""Zenoh configurations of the fleet: the district's router (user/password authentication,
an access-control list that lets each truck write only its own keys and query the map) and
a truck's client. Loopback or configured addresses only; no scouting."""

from __future__ import annotations

import json
from pathlib import Path

from applicator_control.fleet.segment_codec import check_name

MAP_QUERY = 'fleet/{agency}/map/near'
"""Queryable of the current map: `?lat=..;lon=..;radius_m=..;newer_than=..[;mu_below=..]`."""

_NO_SCOUTING = {'multicast': {'enabled': False}, 'gossip': {'enabled': False}}


class FleetConfigError(ValueError):
    """A credentials file or endpoint that cannot be used."""


def read_credentials(path: Path) -> dict[str, str]:
    """`user:password` per line (Zenoh's usrpwd dictionary file); '#' starts a comment."""
    users = {}
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        user, sep, password = line.partition(':')
        if not sep or not password:
            raise FleetConfigError(f'{path}:{n}: expected user:password')
        users[check_name('user', user)] = password
    if not users:
        raise FleetConfigError(f'{path}: no user')
    return users


def truck_acl(agency: str, trucks: list[str]) -> dict:
    """Deny by default; each truck may put and query its own keys and query the map, and
    receive the replies to those queries."""
    check_name('agency', agency)
    rules, subjects, policies = [], [], []
    map_key = MAP_QUERY.format(agency=agency)
    for truck in trucks:
        own = f'fleet/{agency}/{check_name("truck", truck)}/**'
        rules += [
            {'id': f'{truck}-in', 'messages': ['put', 'query'], 'flows': ['ingress'],
             'permission': 'allow', 'key_exprs': [own, map_key]},
            {'id': f'{truck}-out', 'messages': ['reply'], 'flows': ['egress'],
             'permission': 'allow', 'key_exprs': [own, map_key]},
        ]
        subjects.append({'id': f'{truck}-user', 'usernames': [truck]})
        policies.append({'rules': [f'{truck}-in', f'{truck}-out'],
                         'subjects': [f'{truck}-user']})
    return {'enabled': True, 'default_permission': 'deny', 'rules': rules,
            'subjects': subjects, 'policies': policies}


def router_config(listen: list[str], agency: str,
                  credentials_file: Path | None = None) -> dict:
    """A router listening on `listen` only; with `credentials_file`, only its users get
    in and the access-control list of `truck_acl` applies to them."""
    config: dict = {'mode': 'router', 'listen': {'endpoints': list(listen)},
                    'connect': {'endpoints': []}, 'scouting': _NO_SCOUTING}
    if credentials_file is not None:
        trucks = sorted(read_credentials(credentials_file))
        config['transport'] = {'auth': {'usrpwd': {
            'dictionary_file': str(Path(credentials_file).resolve())}}}
        config['access_control'] = truck_acl(agency, trucks)
    return config


def client_config(connect: list[str], user: str | None = None,
                  password: str | None = None) -> dict:
    """A client of the router(s) at `connect`, retrying forever (the link drops)."""
    config: dict = {
        'mode': 'peer', 'connect': {
            'endpoints': list(connect), 'timeout_ms': {'peer': -1},
            'exit_on_failure': {'peer': False},
            'retry': {'period_init_ms': 200, 'period_max_ms': 2000, 'period_increase_factor': 2},
        },
        'listen': {'endpoints': []}, 'scouting': _NO_SCOUTING,
    }
    if user is not None:
        config['transport'] = {'auth': {'usrpwd': {'user': user, 'password': password or ''}}}
    return config


def zenoh_config(config: dict):
    """The zenoh.Config of a dict (JSON is JSON5)."""
    import zenoh
    return zenoh.Config.from_json5(json.dumps(config))

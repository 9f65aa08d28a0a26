"""fleet_map_service: the district side of the fleet's friction map.

  fleet_map_service serve --database fleet.sqlite --listen tcp/127.0.0.1:7447 \
      --credentials trucks.txt            # run the router and the service until SIGINT
  fleet_map_service export --database fleet.sqlite --geojson map.geojson --png map.png \
      --gpkg map.gpkg

`--database` is a SQLite file or a `postgresql://` URL (PostGIS). With `--connect` the
service joins an agency's router instead of running one.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import signal
import sys
import threading
import time

import zenoh

from applicator_control.fleet.district import District
from applicator_control.fleet.friction_map import current_map
from applicator_control.fleet.map_export import write_geojson, write_geopackage, write_png
from applicator_control.fleet.segment_codec import FleetFormatError
from applicator_control.fleet.segment_store import StoreError, open_store
from applicator_control.fleet.zenoh_config import (
    FleetConfigError,
    client_config,
    read_credentials,
)


def _serve(args: argparse.Namespace) -> int:
    store = open_store(args.database)
    config = None
    if args.connect:
        password = read_credentials(args.credentials)[args.user] \
            if args.user and args.credentials else None
        config = client_config(args.connect, args.user, password)
    district = District(store, args.agency, args.listen, args.credentials, config).start()
    service = district.service
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    where = f'connected to {args.connect}' if args.connect else f'router on {args.listen}'
    print(f'fleet_map_service: agency {args.agency}, {where}, database {args.database}',
          flush=True)

    def status() -> None:
        print(f'stored {service.stored} duplicates {service.duplicates} refused '
              f'{service.refused} store_errors {service.store_errors}', flush=True)
    while not stop.wait(args.status_period):
        status()
    district.stop()
    store.close()
    status()
    return 0


def _export(args: argparse.Namespace) -> int:
    store = open_store(args.database)
    now = args.now if args.now is not None else time.time()
    segments = store.segments(now - args.max_age)
    store.close()
    cells = current_map(segments, now, cell_m=args.cell, max_age_s=args.max_age)
    if args.geojson:
        write_geojson(args.geojson, segments, cells, now)
    if args.gpkg:
        write_geopackage(args.gpkg, segments, cells, now)
    if args.png:
        write_png(args.png, cells, f'{len(cells)} cells from {len(segments)} segments of '
                  f'{len({s.truck for s in segments})} trucks')
    written = [str(p) for p in (args.geojson, args.gpkg, args.png) if p]
    print(', '.join([f'{len(segments)} segments, {len(cells)} map cells', *written]))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='fleet_map_service', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='command', required=True)
    serve = sub.add_parser('serve', help='store segments and answer map queries')
    serve.add_argument('--database', required=True)
    serve.add_argument('--agency', default='district')
    serve.add_argument('--listen', action='append', default=None,
                       help='router endpoint (default tcp/127.0.0.1:7447); repeatable')
    serve.add_argument('--connect', action='append', default=[],
                       help="join this router instead of running one; repeatable")
    serve.add_argument('--credentials', type=Path,
                       help='user:password lines of the trucks (enables authentication and '
                            'the access-control list)')
    serve.add_argument('--user', help='with --connect: this service\'s user in --credentials')
    serve.add_argument('--status-period', type=float, default=10.0)
    export = sub.add_parser('export', help='write the current map')
    export.add_argument('--database', required=True)
    export.add_argument('--geojson', type=Path)
    export.add_argument('--png', type=Path)
    export.add_argument('--gpkg', type=Path, help='GeoPackage: fleet_segments, friction_cells')
    export.add_argument('--max-age', type=float, default=6 * 3600.0, help='s')
    export.add_argument('--cell', type=float, default=25.0, help='m, map cell size')
    export.add_argument('--now', type=float, help='s since the epoch (default: now)')
    args = parser.parse_args(argv)
    if args.command == 'serve' and args.listen is None:
        args.listen = ['tcp/127.0.0.1:7447']
    try:
        return _serve(args) if args.command == 'serve' else _export(args)
    except (FleetConfigError, FleetFormatError, StoreError, OSError, zenoh.ZError) as error:
        print(f'fleet_map_service: {error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())

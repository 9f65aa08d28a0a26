"""Three simulated trucks and the district map service on this machine, over loopback.

    python scripts/fleet_demo.py [--out-dir results/fleet_demo] [--segments 60]

Starts `fleet_map_service serve` (router on a free 127.0.0.1 port, user/password and the
trucks' access-control list, SQLite), three `fleet_link_node`s in the namespaces
/plow_1../plow_3, and feeds each `treatment/segment` with a drive along the simulated
route (an icy stretch in the middle). Then writes the district map: district.sqlite,
district.geojson, district.gpkg and district.png in --out-dir.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import subprocess
import sys
import time

import rclpy

from applicator_control.fleet.district import free_tcp_endpoint
from applicator_control.fleet.segment_store import SqliteStore
from applicator_control.treatment_logger_node import SEGMENT_QOS
from friction_msgs.msg import TreatmentSegment

from fleet_helpers import segment_message
from node_processes import executable, interrupt, start, wait_until

TRUCKS = ('plow_1', 'plow_2', 'plow_3')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--out-dir', type=Path, default=Path('results/fleet_demo'))
    parser.add_argument('--segments', type=int, default=60, help='per truck')
    args = parser.parse_args()
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)
    database = out / 'district.sqlite'
    database.unlink(missing_ok=True)
    credentials = out / 'trucks.txt'
    credentials.write_text(''.join(f'{t}:demo-secret-{i}\n' for i, t in enumerate(TRUCKS)))
    endpoint = free_tcp_endpoint()
    service = subprocess.Popen(
        [str(executable('applicator_control', 'fleet_map_service')), 'serve',
         '--database', str(database), '--listen', endpoint, '--credentials',
         str(credentials), '--status-period', '2'], start_new_session=True)
    links = [start('applicator_control', 'fleet_link_node', '--ros-args',
                   '-r', f'__ns:=/{t}', '-p', f'truck:={t}', '-p', f'router:={endpoint}',
                   '-p', f'credentials_file:={credentials}',
                   '-p', f'outbox_file:={out / (t + "_outbox.sqlite")}')
             for t in TRUCKS]
    rclpy.init()
    node = rclpy.create_node('fleet_demo_feed')
    pubs = [node.create_publisher(TreatmentSegment, f'/{t}/treatment/segment', SEGMENT_QOS)
            for t in TRUCKS]
    try:
        if not wait_until(lambda: all(p.get_subscription_count() for p in pubs), 30):
            raise SystemExit('the fleet links did not start')
        now = time.time()
        for n in range(1, args.segments + 1):
            for i, pub in enumerate(pubs):
                icy = args.segments // 3 <= n < 2 * args.segments // 3
                mu = (0.25 if icy else 0.75) + 0.05 * i
                msg = segment_message(n, now - 600 * (2 - i) + n, mu)
                msg.segment_id = n
                pub.publish(msg)
            time.sleep(0.05)
        store = SqliteStore(database)
        total = len(TRUCKS) * args.segments
        stored = wait_until(lambda: len(store.segments()) == total, 60)
        print(f'{len(store.segments())} of {total} segments stored', flush=True)
        store.close()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        for proc in links:
            interrupt(proc)
        service.send_signal(2)
        service.wait(30)
    code = subprocess.call([str(executable('applicator_control', 'fleet_map_service')),
                            'export', '--database', str(database),
                            '--geojson', str(out / 'district.geojson'),
                            '--gpkg', str(out / 'district.gpkg'),
                            '--png', str(out / 'district.png')])
    return 0 if stored and code == 0 else 1


if __name__ == '__main__':
    sys.exit(main())

"""Fleet benchmark on this machine's loopback: N simulated trucks each sending a segment
per second through one router to the map service, with one truck offline, the router
restarted and (with --postgres) the database restarted while they drive.

    nice python bench/fleet_load.py [--trucks 200] [--drive-s 60] [--outage-s 600] \
        [--postgres] [--router-restart-at 20] [--db-restart-at 40]

The map service (`fleet_map_service serve`, router in the same process) runs as its own
process; the trucks run in --workers processes, each truck a fleet outbox and uplink of
its own (`fleet.uplink`), the same code as fleet_link_node. A segment's latency is from
its creation (its end_time) to the commit in the district's database, after which the
map queryable returns it; a probe truck also measures create -> first `map/near` answer
holding it. Every segment must be stored exactly once, in each truck's order. Prints the
numbers and the service process's CPU and peak RSS; exit 1 on a lost, duplicated or
reordered segment or a backlog later than 60 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time

import psutil

from applicator_control.fleet.district import free_tcp_endpoint
from applicator_control.fleet.map_service import query_near
from applicator_control.fleet.outbox import Outbox
from applicator_control.fleet.uplink import Uplink
from applicator_control.fleet.zenoh_config import client_config, zenoh_config

from _paths import isolate_dds  # also puts scripts/ and tests/ on sys.path
from fleet_helpers import fleet_segment
from node_processes import executable

AGENCY = 'district'


def _truck_loop(name: str, index: int, endpoint: str, box: Path, start: float, drive_s: float,
                outage: tuple[float, float] | None, stats: dict) -> None:
    """One truck: a segment per second for `drive_s`; during `outage` its link is closed."""
    import zenoh
    outbox = Outbox(box)
    session = zenoh.open(zenoh_config(client_config([endpoint])))
    uplink = Uplink(session, outbox, ack_timeout_s=2.0)
    uplink.start()
    offset = 0.01 * (index % 100)
    n = 0
    reconnected = None
    while True:
        t = start + offset + n
        if t > start + drive_s:
            break
        time.sleep(max(0.0, t - time.time()))
        if outage and uplink is not None and time.time() >= start + outage[0] \
                and reconnected is None:
            uplink.stop()
            session.close()
            uplink = None
            stats['backlog_start_seq'] = n + 1
        if outage and uplink is None and time.time() >= start + outage[1]:
            session = zenoh.open(zenoh_config(client_config([endpoint])))
            uplink = Uplink(session, outbox, ack_timeout_s=2.0)
            uplink.start()
            reconnected = time.time()
            stats['reconnected'] = reconnected
            stats['backlog_end_seq'] = n
        n += 1
        segment = fleet_segment(name, n, time.time(), 0.3 + 0.5 * ((n + index) % 7) / 7,
                                offset_m=37.0 * index)
        outbox.put(segment) if uplink is None else uplink.queue(segment)
    stats['sent'] = n
    deadline = time.monotonic() + 90
    while len(outbox) and time.monotonic() < deadline:
        time.sleep(0.2)
    stats['left_queued'] = len(outbox)
    if uplink is not None:
        uplink.stop()
    session.close()
    outbox.close()


def worker(args: argparse.Namespace) -> None:
    names = args.worker.split(',')
    stats = {n: {} for n in names}
    threads = [threading.Thread(target=_truck_loop, args=(
        n, int(n.split('-')[1]), args.endpoint, Path(args.tmp) / f'{n}.sqlite', args.start,
        args.drive_s, (args.outage_from, args.outage_from + args.outage_s)
        if n == 'truck-0' and args.outage_s > 0 else None, stats[n])) for n in names]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print(json.dumps(stats), flush=True)


def _service(database: str, endpoint: str) -> subprocess.Popen:
    return subprocess.Popen([str(executable('applicator_control', 'fleet_map_service')),
                             'serve', '--database', database, '--agency', AGENCY,
                             '--listen', endpoint, '--status-period', '5'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


def _stop(proc: subprocess.Popen) -> tuple[float, float]:
    """SIGINT the service; its (CPU s, peak RSS MB) from /proc before it exits."""
    p = psutil.Process(proc.pid)
    cpu = sum(p.cpu_times()[:2])
    with open(f'/proc/{proc.pid}/status') as f:
        hwm = next(int(line.split()[1]) for line in f if line.startswith('VmHWM')) / 1024
    proc.send_signal(signal.SIGINT)
    proc.wait(30)
    return cpu, hwm


def _rows(database: str) -> list[tuple[str, int, float, float, int]]:
    sql = 'SELECT truck, seq, end_time, received, arrival FROM fleet_segment ORDER BY arrival'
    if database.startswith('postgresql://'):
        import psycopg
        with psycopg.connect(database) as c:
            return c.execute(sql).fetchall()
    with sqlite3.connect(database) as c:
        return c.execute(sql).fetchall()


def _probe(endpoint: str, until: float, out: list[float]) -> None:
    """Create a segment at a spot of its own and time until a map query returns it."""
    import zenoh
    session = zenoh.open(zenoh_config(client_config([endpoint])))
    outbox = Outbox(Path(tempfile.mkdtemp(prefix='fleet-probe-')) / 'o.sqlite')
    uplink = Uplink(session, outbox)
    uplink.start()
    n = 0
    while time.time() < until:
        n += 1
        s = fleet_segment('probe', n, time.time(), offset_m=2500.0 + 20 * n)
        t0 = time.time()
        uplink.queue(s)
        while time.time() < t0 + 10:
            found = query_near(session, AGENCY, s.latitude[2], s.longitude[2], 1.0, t0 - 1.0)
            if found and any(f.seq == n and f.truck == 'probe' for f in found):
                out.append(time.time() - t0)
                break
            time.sleep(0.02)
        time.sleep(1.0)
    uplink.stop()
    session.close()


def p95(xs: list[float]) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, math.ceil(0.95 * len(xs)) - 1)] if xs else math.nan


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--trucks', type=int, default=200)
    parser.add_argument('--drive-s', type=float, default=60.0)
    parser.add_argument('--outage-s', type=float, default=600.0)
    parser.add_argument('--outage-from', type=float, default=5.0)
    parser.add_argument('--router-restart-at', type=float, default=20.0,
                        help='s into the drive; negative: none')
    parser.add_argument('--db-restart-at', type=float, default=40.0,
                        help='s into the drive (with --postgres); negative: none')
    parser.add_argument('--postgres', action='store_true')
    parser.add_argument('--workers', type=int, default=4)
    parser.add_argument('--worker', help=argparse.SUPPRESS)
    parser.add_argument('--endpoint', help=argparse.SUPPRESS)
    parser.add_argument('--tmp', help=argparse.SUPPRESS)
    parser.add_argument('--start', type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args)
        return 0
    if not 1 <= args.trucks <= 200:
        parser.error('--trucks is 1..200')
    drive_s = max(args.drive_s, args.outage_from + args.outage_s + 10.0)
    tmp = Path(tempfile.mkdtemp(prefix='fleet-bench-'))
    endpoint = free_tcp_endpoint()
    pg = None
    if args.postgres:
        from postgres_server import PostgresServer
        pg = PostgresServer().start()
        database = pg.dsn
    else:
        database = str(tmp / 'district.sqlite')
    service = _service(database, endpoint)
    time.sleep(2.0)
    start = time.time() + 3.0
    names = [f'truck-{i}' for i in range(args.trucks)]
    groups = [names[i::args.workers] for i in range(args.workers)]
    workers = [subprocess.Popen(
        [sys.executable, __file__, '--worker', ','.join(g), '--endpoint', endpoint,
         '--tmp', str(tmp), '--start', str(start), '--drive-s', str(drive_s),
         '--outage-s', str(args.outage_s), '--outage-from', str(args.outage_from)],
        stdout=subprocess.PIPE, text=True) for g in groups if g]
    probe_latency: list[float] = []
    probe = threading.Thread(target=_probe, args=(endpoint, start + drive_s, probe_latency))
    time.sleep(max(0.0, start - time.time()))
    probe.start()
    cpu_total, hwm = 0.0, 0.0
    events = []
    if args.router_restart_at >= 0:
        events.append((args.router_restart_at, 'router'))
    if pg is not None and args.db_restart_at >= 0:
        events.append((args.db_restart_at, 'database'))
    for at, what in sorted(events):
        time.sleep(max(0.0, start + at - time.time()))
        if what == 'router':
            cpu, peak = _stop(service)
            cpu_total, hwm = cpu_total + cpu, max(hwm, peak)
            time.sleep(2.0)
            service = _service(database, endpoint)
        else:
            pg.restart()
        print(f'{what} restarted at {time.time() - start:.1f} s', flush=True)
    stats = {}
    for w in workers:
        out, _ = w.communicate(timeout=drive_s + 300)
        stats.update(json.loads(out.strip().splitlines()[-1]))
    probe.join(30)
    wall = time.time() - start
    cpu, peak = _stop(service)
    cpu_total, hwm = cpu_total + cpu, max(hwm, peak)
    rows = [r for r in _rows(database) if r[0] != 'probe']
    if pg is not None:
        pg.__exit__(None, None, None)

    sent = sum(s['sent'] for s in stats.values())
    by_truck: dict[str, list[int]] = {}
    for truck, seq, *_ in rows:
        by_truck.setdefault(truck, []).append(seq)
    complete = all(by_truck.get(n) == list(range(1, stats[n]['sent'] + 1)) for n in names)
    # the offline truck's backlog waits by design: its latency is the backlog's own figure
    latency = [received - end for truck, _, end, received, _ in rows
               if not (args.outage_s > 0 and truck == 'truck-0')]
    outage = stats['truck-0']
    backlog_ok, backlog_s = True, math.nan
    if args.outage_s > 0:
        backlog = [r for r in rows if r[0] == 'truck-0'
                   and outage['backlog_start_seq'] <= r[1] <= outage['backlog_end_seq']]
        backlog_s = max(r[3] for r in backlog) - outage['reconnected']
        backlog_ok = len(backlog) == outage['backlog_end_seq'] - outage['backlog_start_seq'] + 1 \
            and [r[1] for r in backlog] == sorted(r[1] for r in backlog) and backlog_s <= 60.0
    print(f'trucks {args.trucks}, drive {drive_s:.0f} s, database '
          f'{"PostgreSQL+PostGIS" if pg else "SQLite"}, events {events}')
    print(f'segments sent {sent}, stored {len(rows)}, every truck complete, once, in order: '
          f'{complete}')
    print('latency create -> stored (queryable), the offline truck aside: p50 '
          f'{sorted(latency)[len(latency) // 2]:.3f} s'
          f', p95 {p95(latency):.3f} s, max {max(latency):.3f} s')
    print(f'probe create -> map/near answer: n {len(probe_latency)}, '
          f'p95 {p95(probe_latency):.3f} s, max {max(probe_latency, default=math.nan):.3f} s')
    if args.outage_s > 0:
        print(f'truck-0 offline {args.outage_s:.0f} s: backlog seq {outage["backlog_start_seq"]}'
              f'..{outage["backlog_end_seq"]} stored complete, in order within '
              f'{backlog_s:.2f} s of reconnecting: {backlog_ok}')
    print(f'router + map service process: CPU {cpu_total:.1f} s over {wall:.0f} s '
          f'({100 * cpu_total / wall:.0f} % of one core), peak RSS {hwm:.0f} MB')
    print(f'trucks left queued at the end: {sum(s["left_queued"] for s in stats.values())}')
    return 0 if complete and backlog_ok and len(rows) == sent else 1


if __name__ == '__main__':
    os.environ.setdefault('ZENOH_LOG', 'error')
    isolate_dds()
    sys.exit(main())

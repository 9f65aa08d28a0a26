"""Soak benchmark: an hour of simulated winter driving replayed through the whole graph.

    python bench/soak.py [--duration-s 3600] [--out-dir results/soak] [--max-rss-mb 150]

The drive is long_dry_drive (45 mph, lane changes, curves, slowdowns, bumps) on dry
asphalt broken by packed snow, ice and slush every 4.3 km. It is simulated into a bag
once and kept in --cache-dir. Every node of the snowplow graph then runs on the bag's
time: roadwatch_node reads a simulated RoadWatch sensor on a pty at --pavement-f (cold
enough for spot treatment), and daq_node replays the bag (`source:=bag`,
`rate_factor:=0`, `publish_clock:=true`) as fast as its slowest subscriber takes the
samples. The processes get the regression replay's lock-step Fast DDS profile
(tests/regression/replay.py): the replay waits for the slowest node, so /clock cannot
run ahead of the estimates and nothing is dropped.

A recorder in this process counts what arrives on each topic against what was sent:
the bag's sample messages for the three sample streams, and the publisher's own sequence
numbers for the surface events and applicator commands. Every --sample-s it reads each
node's RSS from /proc/<pid>/status, and at the end the peak (VmHWM) and CPU time
(/proc/<pid>/stat). It prints a table and writes soak.json and soak_rss.png into
--out-dir. The exit status is 1 when a message was lost, a node's peak RSS exceeded
--max-rss-mb or a node did not stop cleanly. MB here are 2**20 bytes.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import hashlib
import itertools
import json
import math
import os
from pathlib import Path
import shutil
import subprocess
import tempfile
import threading
import time
from typing import Any

import numpy as np
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
import yaml

from daq_driver.scenario import load_scenario, resolve_scenario
from daq_driver.scenario_export import main as simulate
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionEstimate,
    SurfaceChangeEvent,
    WheelSamples,
)
from roadwatch_driver.simulator import RoadWatchSimulator
from snowplow_runtime.units import fahrenheit_to_celsius

from _paths import RESULTS, isolate_dds  # also puts scripts/ and tests/ on sys.path
from node_processes import start
from snowplow_graph import GRAPH
from topic_probe import TopicProbe

# isort: split
from regression.make_bags import PAVEMENT_F  # tests/ is on sys.path once _paths ran
from regression.replay import (
    CLOCK,
    COMMAND,
    COMPENSATED,
    ESTIMATE,
    EVENT,
    KEEP_ALL,
    LATCHED,
    LOCKSTEP_PROFILE,
    MATCHED,
    PAVEMENT,
    SAMPLES,
    SETTLE_S,
    STATE,
    TAIL_S,
    ClockRunner,
    bag_summary,
    environment,
    graph_matched,
    node_args,
    stop_graph,
    wait_for,
)

BASE_SCENARIO = 'long_dry_drive'
WINTER_LAP: tuple[tuple[str, float, float], ...] = (
    # surface, length m, transition m into it
    ('dry_asphalt', 900.0, 30.0),
    ('packed_snow', 250.0, 25.0),
    ('dry_asphalt', 1200.0, 25.0),
    ('ice', 150.0, 15.0),
    ('dry_asphalt', 1500.0, 15.0),
    ('slush', 300.0, 30.0),
)
"""The road surfaces of one lap, repeated for the whole drive. The snow starts 45 s into
it at 45 mph, so a 300 s run already crosses every kind of transition."""

DAQ = 'daq_node'
NODES = tuple(name for _, name in GRAPH)
SOAK_MATCHED = {**MATCHED, PAVEMENT: (1, 1), CLOCK: (0, len(NODES) - 1)}
"""As the regression replay's graph, plus roadwatch_node publishing the temperature and
on the bag's time; daq_node, the clock's source, starts once this holds."""
ROADWATCH_RATE_HZ = 10.0
"""Frames per wall second from the simulated sensor: at a speed-up S the temperature is
S / rate old on the data clock at worst, and the controller calls it stale after 5 s."""
COUNTED = {
    SAMPLES: WheelSamples,
    COMPENSATED: WheelSamples,
    ESTIMATE: FrictionEstimate,
    EVENT: SurfaceChangeEvent,
    COMMAND: ApplicationCommand,
}
"""Topics whose losses are counted; each has a single publisher."""
FROM_BAG = (SAMPLES, COMPENSATED, ESTIMATE)
"""One message per sample message of the bag."""
WARM_UP = 0.1
"""Share of the replay after which the RSS counts as warmed up."""
CLOCK_TICK_S = 1.0 / os.sysconf('SC_CLK_TCK')


def soak_scenario(duration_s: float) -> dict[str, Any]:
    """BASE_SCENARIO's speed, manoeuvres and bumps for `duration_s`, on WINTER_LAP laps."""
    path = resolve_scenario(BASE_SCENARIO)
    reach_m = duration_s * max(load_scenario(path).speed.speeds_mps)
    lap_m = sum(length for _, length, _ in WINTER_LAP)
    laps = math.ceil(reach_m / lap_m)
    surfaces: list[dict[str, Any]] = [
        {'surface': surface, 'length_m': length_m, 'transition_m': transition_m}
        for _ in range(laps) for surface, length_m, transition_m in WINTER_LAP]
    del surfaces[0]['transition_m']
    surfaces.append({'surface': 'dry_asphalt', 'transition_m': WINTER_LAP[0][2]})
    return {**yaml.safe_load(path.read_text(encoding='utf-8')), 'name': 'soak_drive',
            'description': f'{BASE_SCENARIO} over snow, ice and slush every {lap_m:g} m',
            'duration_s': duration_s, 'surfaces': surfaces}


def cached_bag(duration_s: float, cache_dir: Path) -> Path:
    """The soak drive's bag in `cache_dir`, simulated first if it is not there yet."""
    text = yaml.safe_dump(soak_scenario(duration_s), sort_keys=False)
    name = f'soak_drive_{duration_s:g}s_{hashlib.sha256(text.encode()).hexdigest()[:12]}'
    bag = cache_dir / name
    if (bag / 'metadata.yaml').is_file():
        return bag
    cache_dir.mkdir(parents=True, exist_ok=True)
    scenario = cache_dir / f'{name}.yaml'
    scenario.write_text(text, encoding='utf-8')
    partial = cache_dir / f'{name}.partial'
    shutil.rmtree(partial, ignore_errors=True)
    print(f'simulating {duration_s:g} s of driving into {bag} ...', flush=True)
    if simulate(['--scenario', str(scenario), '--output-bag', str(partial)]) != 0:
        raise RuntimeError(f'simulating {scenario} failed')
    partial.rename(bag)
    return bag


@dataclass
class Tally:
    """Messages of one topic received here, and the highest publication sequence number
    among them: how many its single publisher has sent (DDS counts from 1)."""

    received: int = 0
    published: int = 0

    def add(self, _raw: bytes, info: dict[str, int]) -> None:
        self.received += 1
        self.published = max(self.published, info['publication_sequence_number'])


class Recorder:
    """Counts the messages of COUNTED as they arrive here and follows /clock."""

    def __init__(self, probe: TopicProbe) -> None:
        self.tallies = {topic: Tally() for topic in COUNTED}
        for topic, msg_type in COUNTED.items():
            probe.node.create_subscription(msg_type, topic, self.tallies[topic].add, KEEP_ALL,
                                           raw=True)
        probe.node.create_subscription(Clock, CLOCK, self._on_clock, KEEP_ALL)
        self.first: tuple[int, float] | None = None
        """(clock ns, monotonic s) of the first /clock tick."""
        self.newest: tuple[int, float] = (0, 0.0)

    def _on_clock(self, msg: Clock) -> None:
        tick = (Time.from_msg(msg.clock).nanoseconds, time.monotonic())
        if self.first is None:
            self.first = tick
        self.newest = tick

    def data_s(self) -> float | None:
        """Data time the graph has reached since the first tick (None before it)."""
        return None if self.first is None else (self.newest[0] - self.first[0]) * 1e-9


@dataclass(frozen=True)
class Usage:
    """A process's memory and CPU time at one moment."""

    rss_mb: float
    peak_mb: float
    cpu_s: float


def usage(pid: int) -> Usage:
    """RSS and its peak (/proc/<pid>/status VmRSS, VmHWM), utime + stime (/proc/<pid>/stat)."""
    status = dict(line.split(':', 1) for line in
                  Path(f'/proc/{pid}/status').read_text().splitlines() if ':' in line)
    # the fields after the command, which may contain anything but ends with ')'
    stat = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    utime, stime = int(stat[11]), int(stat[12])
    return Usage(int(status['VmRSS'].split()[0]) / 1024, int(status['VmHWM'].split()[0]) / 1024,
                 (utime + stime) * CLOCK_TICK_S)


def usages(procs: dict[str, subprocess.Popen]) -> dict[str, Usage]:
    """`usage` of every process of `procs` still running."""
    found = {}
    for name, proc in list(procs.items()):
        try:
            found[name] = usage(proc.pid)
        except (FileNotFoundError, ProcessLookupError):  # it has exited
            continue
    return found


class RssSampler:
    """Every `period_s`, the RSS of each process of `procs`, with the data time reached."""

    def __init__(self, procs: dict[str, subprocess.Popen], recorder: Recorder,
                 period_s: float) -> None:
        self.rows: list[tuple[float, float | None, dict[str, float]]] = []
        """(monotonic s, data s, RSS MB per node)."""
        self._procs, self._recorder, self._period_s = procs, recorder, period_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            self.sample()
            if self._stop.wait(self._period_s):
                return

    def sample(self) -> None:
        rss = {name: u.rss_mb for name, u in usages(self._procs).items()}
        self.rows.append((time.monotonic(), self._recorder.data_s(), rss))

    def close(self) -> None:
        self._stop.set()
        self._thread.join()


@dataclass
class SoakRun:
    """How one replay went: message counts, RSS samples, resources and times (monotonic s).

    CPU times count from just before daq_node started, so for daq_node itself they
    include its start-up."""

    expected: dict[str, int]
    received: dict[str, int]
    rows: list[tuple[float, float | None, dict[str, float]]]
    cpu_before: dict[str, float]
    final: dict[str, Usage]
    exits: dict[str, tuple[int, str]]
    started: float
    """The graph's nodes were started."""
    replay_start: float
    """daq_node was started."""
    replay_end: float
    """The last estimate arrived."""
    stopped: float
    """The resources were read for the last time, before the nodes were stopped."""
    data_s: float
    clock_wall_s: float
    """Wall time from the first to the last /clock tick of the bag."""
    relay_on_edges: int
    relay_ended_off: bool


def run_soak(bag: Path, pavement_f: float, sample_s: float) -> SoakRun:
    """Replay `bag` through the whole graph in lock-step and measure it."""
    published, end_ns = bag_summary(bag)
    batches = published[SAMPLES]
    timeout_s = 120.0 + 2.0 * end_ns * 1e-9  # slower than half real time is a failure
    profile = {'FASTRTPS_DEFAULT_PROFILES_FILE': str(LOCKSTEP_PROFILE)}
    procs: dict[str, subprocess.Popen] = {}
    sampler: RssSampler | None = None
    clock: ClockRunner | None = None
    with tempfile.TemporaryDirectory() as tmp, RoadWatchSimulator(
            rate_hz=ROADWATCH_RATE_HZ, pavement_temperature_c=fahrenheit_to_celsius(pavement_f),
            link_path=str(Path(tmp) / 'roadwatch')) as sensor, \
            TopicProbe('soak_recorder') as probe:
        probe.record(STATE, ApplicatorState, LATCHED)
        recorder = Recorder(probe)
        try:
            started = time.monotonic()
            with environment(**profile):
                for package, name in GRAPH:
                    if name != DAQ:
                        procs[name] = start(package, name, *node_args(
                            name, {'roadwatch_node': {'port': sensor.link_path}}))
            sampler = RssSampler(procs, recorder, sample_s)
            wait_for(procs, lambda: graph_matched(probe, SOAK_MATCHED), 60.0,
                     'the graph to match')
            time.sleep(SETTLE_S)
            cpu_before = {name: u.cpu_s for name, u in usages(procs).items()}
            replay_start = time.monotonic()
            with environment(**profile):
                procs[DAQ] = start(
                    'daq_driver', DAQ, '--ros-args', '-p', 'source:=bag', '-p', f'bag.path:={bag}',
                    '-p', 'rate_factor:=0.0', '-p', 'publish_clock:=true',
                    '-p', f'wait_for_subscribers:={MATCHED[SAMPLES][1] + 1}')  # + the recorder
            wait_for(procs, lambda: recorder.tallies[ESTIMATE].received >= batches, timeout_s,
                     f'the estimates of all {batches} sample batches')
            replay_end = time.monotonic()
            first, last = recorder.first, recorder.newest
            clock = ClockRunner(probe, last[0])
            wait_for(procs, lambda: clock.now_ns >= last[0] + TAIL_S * 1e9, 60.0, 'the tail')
            time.sleep(0.2)  # the last command and state follow the last tick
            sampler.close()
            sampler.sample()  # the end, as read just before the nodes stop
            final = usages(procs)
            stopped = time.monotonic()
        finally:
            if sampler is not None:
                sampler.close()
            exits = stop_graph(procs, DAQ, clock or ClockRunner(probe, recorder.newest[0]))
        states = probe.messages(STATE)
    received = {topic: tally.received for topic, tally in recorder.tallies.items()}
    expected = {topic: batches if topic in FROM_BAG else tally.published
                for topic, tally in recorder.tallies.items()}
    on_edges = sum(1 for before, after in itertools.pairwise(states)
                   if after.applicator_on and not before.applicator_on)
    return SoakRun(expected, received, sampler.rows, cpu_before, final, exits, started,
                   replay_start, replay_end, stopped, (last[0] - first[0]) * 1e-9,
                   last[1] - first[1], on_edges, bool(states) and not states[-1].applicator_on)


def node_summary(run: SoakRun, name: str) -> dict[str, Any]:
    """Peak, warmed-up and final RSS of one node, its growth rate and its CPU time."""
    window = run.replay_end - run.replay_start
    rows = [(t, data_s, rss[name]) for t, data_s, rss in run.rows
            if name in rss and run.replay_start <= t and data_s is not None]
    warm = [row for row in rows if row[0] >= run.replay_start + WARM_UP * window]
    hours = np.array([data_s for _, data_s, _ in warm]) / 3600.0
    mb = np.array([rss for _, _, rss in warm])
    slope = float(np.polyfit(hours, mb, 1)[0]) if len(warm) >= 2 and np.ptp(hours) > 0 \
        else None
    cpu_s = run.final[name].cpu_s - run.cpu_before.get(name, 0.0)  # daq_node: from its start
    return {
        'peak_mb': run.final[name].peak_mb,
        'warm_mb': float(mb[0]) if len(mb) else None,
        'end_mb': float(mb[-1]) if len(mb) else None,
        'slope_mb_per_drive_hour': slope,
        'cpu_s': cpu_s,
        'cpu_percent_of_one_core': 100.0 * cpu_s / (run.stopped - run.replay_start),
        'exit_code': run.exits[name][0],
    }


def _number(value: float | None, width: int, decimals: int = 1) -> str:
    return f'{"-":>{width}}' if value is None else f'{value:{width}.{decimals}f}'


def plot_rss(run: SoakRun, max_rss_mb: float, path: Path, title: str) -> None:
    """RSS of each node over wall time, with the replay's start and warm-up marked."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(10, 5.5))
    for name in NODES:
        points = [((t - run.started) / 60.0, rss[name]) for t, _, rss in run.rows if name in rss]
        axes.plot(*zip(*points, strict=True), label=name, linewidth=1.2)
    window = run.replay_end - run.replay_start
    axes.axvline((run.replay_start - run.started) / 60.0, color='grey', linestyle=':',
                 label='replay starts')
    axes.axvline((run.replay_start + WARM_UP * window - run.started) / 60.0, color='grey',
                 linestyle='--', label=f'{WARM_UP:.0%} of the replay')
    axes.axhline(max_rss_mb, color='red', linestyle='--', label=f'limit {max_rss_mb:g} MB')
    axes.set_xlabel('wall time since the nodes started (min)')
    axes.set_ylabel('RSS (MB)')
    axes.set_title(title)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8, loc='lower right')
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration-s', type=float, default=3600.0, help='s of driving')
    parser.add_argument('--out-dir', type=Path, default=RESULTS / 'soak',
                        help='where soak.json and soak_rss.png go (default results/soak/)')
    parser.add_argument('--cache-dir', type=Path, default=RESULTS / 'soak' / 'bags',
                        help='where the simulated bags are kept (default results/soak/bags/)')
    parser.add_argument('--max-rss-mb', type=float, default=150.0,
                        help='peak RSS a node may reach (default 150)')
    parser.add_argument('--sample-s', type=float, default=2.0,
                        help='s between RSS samples (default 2)')
    parser.add_argument('--pavement-f', type=float, default=PAVEMENT_F,
                        help=f'RoadWatch pavement temperature, °F (default {PAVEMENT_F:g})')
    args = parser.parse_args()
    isolate_dds()
    began = time.monotonic()
    bag = cached_bag(args.duration_s, args.cache_dir)
    try:
        run = run_soak(bag, args.pavement_f, args.sample_s)
    except RuntimeError as error:  # a node exited, the graph did not match, a timeout
        print(f'FAIL {error}')
        return 1
    wall_s = time.monotonic() - began
    speed_up = run.data_s / run.clock_wall_s
    nodes = {name: node_summary(run, name) for name in NODES}
    topics = {topic: {'expected': run.expected[topic], 'received': run.received[topic],
                      'lost': run.expected[topic] - run.received[topic],
                      'expected_from': 'bag' if topic in FROM_BAG else 'publisher sequence'}
              for topic in COUNTED}
    failures = [f'{topic}: {t["lost"]} lost' for topic, t in topics.items() if t['lost']]
    failures += [f'{name}: peak RSS {n["peak_mb"]:.1f} MB > {args.max_rss_mb:g} MB'
                 for name, n in nodes.items() if n['peak_mb'] > args.max_rss_mb]
    failures += [f'{name}: exit code {n["exit_code"]}' for name, n in nodes.items()
                 if n['exit_code'] != 0]

    print(f'\n{run.data_s:.0f} s of driving ({bag.name}) in {run.clock_wall_s:.1f} s: '
          f'{speed_up:.2f}× real time; {wall_s:.0f} s wall in all')
    print(f'{"topic":30} {"expected":>9} {"received":>9} {"lost":>5}  expected from')
    for topic, t in topics.items():
        print(f'{topic:30} {t["expected"]:9d} {t["received"]:9d} {t["lost"]:5d}  '
              f'{t["expected_from"]}')
    print(f'\n{"node":28} {"peak MB":>8} {"10% MB":>7} {"end MB":>7} {"MB/drive h":>10} '
          f'{"CPU s":>7} {"CPU %":>6} {"exit":>5}')
    for name, n in nodes.items():
        print(f'{name:28} {n["peak_mb"]:8.1f} {_number(n["warm_mb"], 7)} '
              f'{_number(n["end_mb"], 7)} {_number(n["slope_mb_per_drive_hour"], 10, 2)} '
              f'{n["cpu_s"]:7.1f} {n["cpu_percent_of_one_core"]:6.1f} {n["exit_code"]:5d}')
    print(f'\nrelay: {run.relay_on_edges} ON edges, ended '
          f'{"OFF" if run.relay_ended_off else "ON"}')

    args.out_dir.mkdir(parents=True, exist_ok=True)
    summary = {
        'bag': str(bag), 'data_s': run.data_s, 'replay_wall_s': run.clock_wall_s,
        'speed_up': speed_up, 'wall_s': wall_s, 'max_rss_mb': args.max_rss_mb,
        'warm_up_share': WARM_UP, 'topics': topics, 'nodes': nodes,
        'relay': {'on_edges': run.relay_on_edges, 'ended_off': run.relay_ended_off},
        'rss_samples': [{'wall_s': t - run.started, 'data_s': data_s, 'rss_mb': rss}
                        for t, data_s, rss in run.rows],
        'failures': failures,
    }
    (args.out_dir / 'soak.json').write_text(json.dumps(summary, indent=1), encoding='utf-8')
    plot_rss(run, args.max_rss_mb, args.out_dir / 'soak_rss.png',
             f'soak: {run.data_s:.0f} s of driving at {speed_up:.1f}× real time')
    print(f'wrote {args.out_dir / "soak.json"} and {args.out_dir / "soak_rss.png"}')
    for failure in failures:
        print(f'FAIL {failure}')
    return 1 if failures else 0


if __name__ == '__main__':
    raise SystemExit(main())

"""Replay a regression bag through the running graph and reduce its outputs to key metrics.

    python tests/regression/replay.py NAME [--rate R] [--no-lockstep]

`replay` starts the three friction nodes (`reliable:=true`), controller_node and
relay_node (sim backend), all on the bag's time (`use_sim_time:=true`), waits until the
graph is matched, then plays the bag's inputs with the `play` tool (`publish_clock:=true`,
`rate_factor:=0`: as fast as the subscribers take the messages, reliable keep-all) and
records what the graph publishes. After the bag the clock runs on for TAIL_S of data time,
as it would on the truck when the wheel stops reporting: the controller must then find the
estimate stale and switch the applicator off. The clock then stands still until the
recording is read, so the tail's timer-driven messages (the controller's reports) end at
the same data time on a fast or a loaded machine.

The controller judges its inputs by their age on the clock (an estimate older than 0.5 s
is a fault), so the clock must not run ahead of the friction nodes. The graph's processes
get LOCKSTEP_PROFILE, which bounds the sample streams' queues: the player then waits for
the slowest node, and the clock stays within a few batches of the estimates however fast
or loaded the machine is. `Recording.max_lag_s` measures it. Every time in the metrics is
data time. `key_metrics` turns a recording into the dictionary kept as a golden file,
`compare` lists what differs beyond the tolerances below.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
import math
import os
from pathlib import Path
import subprocess
import threading
import time
from typing import Any

import _workspace  # noqa: F401  (scripts/ and tests/ on sys.path, DDS isolated)
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_runner import (
    Coverage,
    WheelTrack,
    controller_defaults,
    intervals_where,
    spreader_treated,
)
from make_bags import BAGS, PAVEMENT, bag_named
import numpy as np
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Temperature
from std_msgs.msg import Header
import yaml

from daq_driver.bag_io import open_bag
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionEstimate,
    SurfaceChangeEvent,
    WheelSamples,
)

from node_processes import finish, interrupt, start, wait_until
from topic_probe import TopicProbe

HERE = Path(__file__).resolve().parent
GOLDEN_DIR = HERE / 'golden'
LOCKSTEP_PROFILE = HERE / 'lockstep_fastdds.xml'

SAMPLES = '/friction_wheel/samples'
COMPENSATED = '/friction_wheel/compensated'
ESTIMATE = '/friction/estimate'
EVENT = '/friction/surface_event'
DECISION = '/friction/decision'
COMMAND = '/applicator/command'
STATE = '/applicator/state'
DIAGNOSTICS = '/diagnostics'
CLOCK = '/clock'
TRUTH = '/ground_truth/friction'
INPUTS = (SAMPLES, PAVEMENT)
"""What the player publishes into the graph; the ground truth stays in the bag."""

FRICTION_NODES = ('steering_compensation_node', 'filter_node', 'change_detector_node')
GRAPH = (*(('friction_sensing', name) for name in FRICTION_NODES),
         ('applicator_control', 'controller_node'), ('applicator_control', 'relay_node'))
CONTROLLER_STATUS = 'controller_node: applicator control law'

KEEP_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
RECORDED: dict[str, tuple[type, QoSProfile]] = {
    ESTIMATE: (FrictionEstimate, KEEP_ALL),
    EVENT: (SurfaceChangeEvent, LATCHED),
    COMMAND: (ApplicationCommand, KEEP_ALL),
    STATE: (ApplicatorState, LATCHED),
    DIAGNOSTICS: (DiagnosticArray, KEEP_ALL),
}
"""Always recorded, by reliable keep-all readers: the recording itself loses nothing."""
STREAMS: dict[str, tuple[type, QoSProfile]] = {
    SAMPLES: (WheelSamples, KEEP_ALL),
    COMPENSATED: (WheelSamples, KEEP_ALL),
    PAVEMENT: (Temperature, KEEP_ALL),
    CLOCK: (Clock, KEEP_ALL),
}
"""Also recorded when every stream is counted (the replay-speed benchmark)."""

MATCHED: dict[str, tuple[int, int]] = {
    # topic: (publishers, subscribers) besides the probe's, before data may flow
    SAMPLES: (0, 2),            # steering compensation, controller
    COMPENSATED: (1, 1),
    ESTIMATE: (1, 2),           # change detector, controller
    EVENT: (1, 0),
    DECISION: (1, 1),           # controller
    PAVEMENT: (0, 1),           # controller
    COMMAND: (1, 1),            # relay
    STATE: (1, 0),
    CLOCK: (0, len(GRAPH)),     # every node runs on the bag's time
}
SETTLE_S = 3.5
"""s after the graph looks matched from here, so every node has matched its peers too: a
participant starved of CPU while the others sent their first announcements (Fast DDS: a
burst at start-up, then every 3 s) is matched by them at their next one. With 1 s, on a
busy machine, the controller once reported invalid friction 3-4 s into the dropout bag,
which such a late match would explain."""
RELAY_WATCHDOG_S = 10.0
"""relay_node's watchdog counts wall time while its commands come on the bag's time: its
default 1 s would trip whenever the replay pauses (the player waiting for the slowest
node, the clock held at the bag's end until the last estimates are in, a busy machine),
so it gets the largest value allowed on simulated time."""

CONTROLLER_INPUT_AGE_S = 1.0
"""controller_node's estimate_timeout_s and decision_timeout_s here (their largest allowed
value; default 0.5 s): an ON's lease ends that long after the newest estimate, which the
clock leads by up to MAX_LAG_S, and a command reaches the relay a little later in data
time while the replay runs faster than real time."""

RATE_FACTOR = 0.0
"""As fast as the subscribers take the messages."""
MAX_LAG_S = 0.4
"""Data s the clock may run ahead of the newest estimate: within the controller's 0.5 s
estimate timeout (the lock-step profile keeps it near 0.2 s)."""
TAIL_S = 3.0
"""s of data time the clock runs on after the bag: the estimate times out after 0.5 s,
the OFF edge then waits L/V (0.67 s at the slowest bag's 20 mph)."""
TAIL_STEP_S = 0.01
"""s of data time per /clock tick of the tail (the controller's control period) ..."""
TAIL_RATE_FACTOR = 2.0
"""... at this many times real time."""

# --- metrics and tolerances ------------------------------------------------------------
MU_DECIMALS = 3
TIME_STEP_S = 0.05
"""Data times in the metrics are rounded to this."""
SEGMENT_MIN_S = 1.5
"""A steady segment lasts at least this long at constant true μ ..."""
SEGMENT_SETTLE_S = 0.5
"""... and its μ mean starts this long after the true μ settled (filter windows)."""
MU_TOLERANCE = 0.002
"""μ values may differ by this: the friction nodes are deterministic on the sample
stream, so it only absorbs the rounding."""
EDGE_TOLERANCE_S = 0.3
"""Data s an applicator or relay edge may move: a late edge takes effect when the
controller sees the decision, which the clock's lead over the estimates (MAX_LAG_S) moves."""
LATE_TOLERANCE_M = 2.0
"""m an edge may miss and still count as on time: the controller places it from when it
sees the decision, which the clock's lead over the estimates moves by up to EDGE_TOLERANCE_S
(2.7 m at the slowest bag's 20 mph), so a replay's edge that misses less flips between late
and on time from one run to the next."""
ALERT_TOLERANCE_S = 1.1
"""Alert episodes come from the controller's 1 Hz report: start and end within a period."""
TIMER_COUNT_RATIO = 2.0
"""Factor by which the counts of timer-driven messages (heartbeats, states, reports) may
differ from the golden's: rclpy fires a timer on the bag's clock once however many periods
one wake of the executor skipped, so a busier machine sees fewer (a clean CI machine
recorded 306 relay states where the golden has 388). The bound still catches a publisher
that stops or runs away; the counts of data-driven messages (COUNTED_EXACTLY) must be
equal."""
COUNTED_EXACTLY = (SAMPLES, PAVEMENT, ESTIMATE, EVENT)


@dataclass
class Recording:
    """What the graph published during one replay, and how the replay went."""

    bag: Path
    rate_factor: float
    messages: dict[str, list[Any]]
    published: dict[str, int]
    """Messages per topic in the bag: what the player published."""
    data_s: float
    """Data time the bag spans."""
    play_wall_s: float
    """Wall time from the first to the last message played (as the probe received them)."""
    max_lag_s: float
    """The most the clock ran ahead of the newest estimated sample (data s)."""


def bag_summary(path: Path) -> tuple[dict[str, int], int]:
    """Messages per topic in a bag, and the timestamp of its last message (ns)."""
    reader = open_bag(path)
    try:
        return {c.topic: c.msgcount for c in reader.connections}, reader.end_time - 1
    finally:
        reader.close()


def node_args(name: str, overrides: Mapping[str, Mapping[str, object]]) -> list[str]:
    """The ROS arguments of a graph node on the bag's time: lossless friction nodes, a
    relay watchdog that tolerates a paused replay, controller leases longer than the
    clock's lead over the estimates, then `overrides[name]`."""
    args = ['--ros-args', '-p', 'use_sim_time:=true']
    if name in FRICTION_NODES:
        args += ['-p', 'reliable:=true']
    if name == 'relay_node':
        args += ['-p', f'watchdog_s:={RELAY_WATCHDOG_S}']
    if name == 'controller_node':
        args += ['-p', f'estimate_timeout_s:={CONTROLLER_INPUT_AGE_S}',
                 '-p', f'decision_timeout_s:={CONTROLLER_INPUT_AGE_S}']
    for key, value in overrides.get(name, {}).items():
        args += ['-p', f'{key}:={value}']
    return args


@contextmanager
def environment(**values: str) -> Iterator[None]:
    """os.environ with `values` set, for the processes started meanwhile."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                del os.environ[name]
            else:
                os.environ[name] = value


def graph_matched(probe: TopicProbe,
                  matched: Mapping[str, tuple[int, int]] = MATCHED) -> bool:
    """Whether every topic of `matched` has its publishers and subscribers besides the
    probe's, and the probe has the relay's state."""
    graph = probe.node
    for topic, (publishers, subscribers) in matched.items():
        ours = sum(1 for s in graph.subscriptions if s.topic_name == topic)
        if graph.count_publishers(topic) < publishers \
                or graph.count_subscribers(topic) < subscribers + ours:
            return False
    return bool(probe.messages(STATE))  # the relay's latched start-up state


def wait_for(procs: Mapping[str, subprocess.Popen], ready: Callable[[], bool],
             timeout_s: float, what: str) -> None:
    """Wait for `ready`; fail at once, with its output, if a node exits."""
    def dead() -> dict[str, subprocess.Popen]:
        return {n: p for n, p in procs.items() if p.poll() is not None and n != 'play'}

    if not wait_until(lambda: ready() or bool(dead()), timeout_s):
        raise RuntimeError(f'timed out after {timeout_s:g} s waiting for {what}')
    if dead():
        outputs = '\n'.join(f'--- {n} exited with {p.returncode}:\n{finish(p)[1]}'
                            for n, p in dead().items())
        raise RuntimeError(f'node(s) exited while waiting for {what}:\n{outputs}')


class Arrivals:
    """When /clock ticks and estimates came off the wire here (rmw reception times, ns):
    unlike the probe's own arrival times, these do not wait for its executor."""

    def __init__(self, probe: TopicProbe) -> None:
        self.clock: list[tuple[int, int]] = []
        """(received, clock) in ns."""
        self.estimates: list[int] = []
        """Received, ns, in the order of the probe's estimate messages."""
        probe.node.create_subscription(Clock, CLOCK, self._on_clock, KEEP_ALL)
        probe.node.create_subscription(FrictionEstimate, ESTIMATE, self._on_estimate,
                                       KEEP_ALL, raw=True)

    def _on_clock(self, msg: Clock, info: Mapping[str, int]) -> None:
        self.clock.append((info['received_timestamp'], Time.from_msg(msg.clock).nanoseconds))

    def _on_estimate(self, _raw: bytes, info: Mapping[str, int]) -> None:
        self.estimates.append(info['received_timestamp'])

    @property
    def newest_clock_ns(self) -> int:
        return self.clock[-1][1] if self.clock else -1

    def wall_s(self, until_ns: int) -> float:
        """Wall time (s) from the first /clock tick to the last one up to `until_ns`."""
        played = [received for received, clock in self.clock if clock <= until_ns]
        return (played[-1] - played[0]) * 1e-9

    def lag_s(self, estimates: Sequence[FrictionEstimate]) -> float:
        """The most the clock was ahead of the newest estimated sample when an estimate
        arrived: the age of the friction estimate as the controller sees it."""
        clock = list(self.clock)
        received = np.array([r for r, _ in clock])
        newest = np.maximum.accumulate(np.array([c for _, c in clock])) * 1e-9
        lag = 0.0
        for arrived, estimate in zip(list(self.estimates), estimates, strict=False):
            i = int(np.searchsorted(received, arrived, side='right')) - 1
            if i >= 0:
                last = _seconds(estimate.header.stamp) \
                    + (len(estimate.mu) - 1) / estimate.sample_rate
                lag = max(lag, float(newest[i]) - last)
        return lag


class ClockRunner:
    """Runs /clock on from `from_ns` once `ready()`, TAIL_STEP_S of data time per tick at
    TAIL_RATE_FACTOR × real time, on a thread of its own until closed; it holds the clock
    at `until_ns`, so what the graph publishes in the tail does not depend on how late the
    recording is read on a busy machine.

    After `run_free` it keeps running while the nodes are stopped: relay_node on the
    bag's time only sees Ctrl-C while its clock advances.
    """

    def __init__(self, probe: TopicProbe, from_ns: int,
                 ready: Callable[[], bool] = lambda: True,
                 until_ns: float = float('inf')) -> None:
        self._publisher = probe.publisher(CLOCK, Clock, 10)
        self.now_ns = from_ns
        self._ready = ready
        self._until_ns = until_ns
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        step_ns = round(TAIL_STEP_S * 1e9)
        while not self._stop.wait(TAIL_STEP_S / TAIL_RATE_FACTOR):
            if not self._ready() or self.now_ns + step_ns > self._until_ns:
                continue
            self.now_ns += step_ns
            self._publisher.publish(Clock(clock=Time(nanoseconds=self.now_ns).to_msg()))

    def run_free(self) -> None:
        """Tick from now on, ready or not, without end."""
        self._ready = lambda: True
        self._until_ns = float('inf')

    def close(self) -> None:
        self._stop.set()
        self._thread.join()


def stop_graph(procs: dict[str, subprocess.Popen], source: str,
               clock: ClockRunner) -> dict[str, tuple[int, str]]:
    """Stop every process of `procs` with SIGINT and empty it: `source` (what publishes
    the data) first, then relay_node while `clock` runs on, then the others on a still
    clock; `clock` is closed. Returns each one's exit code and output."""
    exits = {name: interrupt(procs.pop(name)) for name in (source,) if name in procs}
    # relay_node sees Ctrl-C only while its clock advances; the others stop more
    # cleanly on a still clock (rclpy can fail taking a message during shutdown)
    clock.run_free()
    if 'relay_node' in procs:
        exits['relay_node'] = interrupt(procs.pop('relay_node'))
    clock.close()
    exits.update({name: interrupt(procs.pop(name)) for name in list(procs)})
    return exits


def replay(bag: Path, overrides: Mapping[str, Mapping[str, object]] | None = None, *,
           rate_factor: float = RATE_FACTOR, lockstep: bool = True,
           count_streams: bool = False, timeout_s: float = 900.0) -> Recording:
    """Play `bag` through the graph and record its outputs, with `count_streams` also
    every stream the bag's messages cross. `overrides`: node name -> {parameter: value};
    `lockstep`: give the processes LOCKSTEP_PROFILE (else Fast DDS's defaults)."""
    overrides = overrides or {}
    published, end_ns = bag_summary(bag)
    recorded = {**RECORDED, **(STREAMS if count_streams else {})}
    procs: dict[str, subprocess.Popen] = {}
    clock: ClockRunner | None = None
    with TopicProbe('regression_probe') as probe:
        for topic, (msg_type, qos) in recorded.items():
            probe.record(topic, msg_type, qos)
        arrivals = Arrivals(probe)
        profile = {'FASTRTPS_DEFAULT_PROFILES_FILE': str(LOCKSTEP_PROFILE)} if lockstep else {}
        try:
            with environment(**profile):
                for package, name in GRAPH:
                    procs[name] = start(package, name, *node_args(name, overrides))
            wait_for(procs, lambda: graph_matched(probe), 60.0, 'the graph to match')
            time.sleep(SETTLE_S)
            subscribers = MATCHED[SAMPLES][1] + (1 if SAMPLES in recorded else 0)
            with environment(**profile):
                procs['play'] = start(
                    'daq_driver', 'play', '--ros-args', '-p', f'bag:={bag}',
                    '-p', f'rate_factor:={rate_factor}', '-p', 'publish_clock:=true',
                    '-p', 'reliable:=true', '-p', f'topics:=[{",".join(INPUTS)}]',
                    '-p', f'wait_for_subscribers:={subscribers}')
            wait_for(procs, lambda: arrivals.newest_clock_ns >= end_ns
                     or procs['play'].poll() is not None, timeout_s, 'the end of the bag')

            def estimated() -> bool:
                return len(probe.messages(ESTIMATE)) >= published[SAMPLES]
            clock = ClockRunner(probe, end_ns, ready=estimated,
                                until_ns=end_ns + round(TAIL_S * 1e9))
            wait_for(procs, lambda: procs['play'].poll() is not None, 60.0, 'the player to exit')
            code, out = interrupt(procs.pop('play'))
            if code != 0:
                got = ', '.join(f'{t} {len(probe.messages(t))}' for t in recorded)
                raise RuntimeError(f'play exited with {code}; received so far: {got}\n{out}')
            wait_for(procs, estimated, timeout_s,
                     f'the estimates of all {published[SAMPLES]} sample batches')
            wait_for(procs, lambda: clock.now_ns >= end_ns + round(TAIL_S * 1e9), 60.0,
                     'the tail')
            time.sleep(0.2)  # the last command and state follow the last tick
            messages = {topic: probe.messages(topic) for topic in recorded}
            lag_s = arrivals.lag_s(messages[ESTIMATE])
            wall_s = arrivals.wall_s(end_ns)
        finally:
            exits = stop_graph(procs, 'play', clock or ClockRunner(
                probe, max(arrivals.newest_clock_ns, 0)))
    failed = {name: out for name, (code, out) in exits.items() if code != 0}
    if failed:
        raise RuntimeError(f'node(s) did not stop cleanly: {failed}')
    return Recording(bag, rate_factor, messages, published, end_ns * 1e-9, wall_s, lag_s)


def _seconds(stamp: TimeMsg) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


# --- reduction to key metrics ----------------------------------------------------------
def _t(seconds: float) -> float:
    """A data time rounded to TIME_STEP_S."""
    return round(round(seconds / TIME_STEP_S) * TIME_STEP_S, 2)


def _mu(value: float) -> float:
    return round(float(value), MU_DECIMALS)


def _bag_messages(bag: Path, topic: str) -> list[Any]:
    """Every message on `topic` in the bag (rosbags' types), in bag order."""
    reader = open_bag(bag)
    try:
        connections = [c for c in reader.connections if c.topic == topic]
        return [reader.deserialize(raw, c.msgtype)
                for c, _, raw in reader.messages(connections=connections)]
    finally:
        reader.close()


def _truth(bag: Path) -> np.ndarray:
    """The simulator's μ per sample sequence number, from the bag."""
    parts = _bag_messages(bag, TRUTH)
    mu = np.empty(sum(len(p.mu) for p in parts))
    for part in parts:
        mu[part.first_sequence:part.first_sequence + len(part.mu)] = part.mu
    return mu


def _estimated_mu(estimates: Sequence[FrictionEstimate], n: int) -> np.ndarray:
    """Estimated μ per sample sequence number; NaN where not valid."""
    mu = np.full(n, np.nan)
    for msg in estimates:
        part = slice(msg.first_sequence, msg.first_sequence + len(msg.mu))
        mu[part] = np.where(np.asarray(msg.valid, bool), msg.mu, np.nan)
    return mu


def mu_segments(truth: np.ndarray, estimate: np.ndarray, rate_hz: float) -> list[dict]:
    """Mean estimated μ over each steady stretch of constant true μ."""
    changes = np.flatnonzero(np.diff(truth) != 0.0) + 1
    starts = np.concatenate(([0], changes))
    ends = np.concatenate((changes, [len(truth)]))
    settle = round(SEGMENT_SETTLE_S * rate_hz)
    segments = []
    for first, end in zip(starts, ends, strict=True):
        if end - first < SEGMENT_MIN_S * rate_hz:
            continue
        window = estimate[first + settle:end]
        valid = window[~np.isnan(window)]
        segments.append({'from_s': _t(first / rate_hz), 'to_s': _t(end / rate_hz),
                         'mu_true': _mu(truth[first]),
                         'mu_mean': _mu(valid.mean()) if len(valid) else None})
    return segments


def decisions(events: Sequence[SurfaceChangeEvent], rate_hz: float) -> list[dict]:
    """Each decision transition of the change detector, in sample order: the sample it
    holds from and the one where the detector places the wheel's crossing."""
    return [{'sequence': int(e.sequence), 'time_s': _t(e.sequence / rate_hz),
             'change_sequence': int(e.change_sequence), 'low_friction': bool(e.low_friction),
             'mu_before': _mu(e.mu_before), 'mu_after': _mu(e.mu_after)}
            for e in sorted(events, key=lambda e: e.sequence)]


def _command_reason(reason: str) -> str:
    """The control-law reason in a command's text: 'apply' for spot treatment, else the
    reason of the stop ('stop: temperature_stale: ...')."""
    if reason.startswith('spot treatment'):
        return 'apply'
    return reason.removeprefix('stop: ').split(':', 1)[0]


def applicator_edges(commands: Sequence[ApplicationCommand]) -> list[dict]:
    """Each change of the commanded applicator state, at its effective (data) time; late
    when it missed more than LATE_TOLERANCE_M."""
    edges, apply = [], False
    for command in commands:
        if command.apply != apply:
            apply = command.apply
            late = command.late and command.lost_length > LATE_TOLERANCE_M
            edges.append({'apply': apply, 'time_s': _t(_seconds(command.effective_time)),
                          'reason': _command_reason(command.reason), 'late': late})
    return edges


def relay_edges(states: Sequence[ApplicatorState]) -> list[dict]:
    """Each switch of the relay output, at the relay's (data) time."""
    edges, on = [], False
    for state in states:
        if state.applicator_on != on:
            on = state.applicator_on
            edges.append({'applicator_on': on, 'time_s': _t(_seconds(state.header.stamp))})
    return edges


def controller_reports(arrays: Sequence[DiagnosticArray]
                       ) -> list[tuple[float, DiagnosticStatus]]:
    """(data time, status) of every report of controller_node's control law."""
    return [(_seconds(a.header.stamp), s) for a in arrays for s in a.status
            if s.name.startswith(CONTROLLER_STATUS)]


def alerts(reports: Sequence[tuple[float, DiagnosticStatus]]) -> list[dict]:
    """Episodes of consecutive controller reports at ERROR with the same decision."""
    episodes: list[dict] = []
    previous = None
    for t, status in reports:
        decision = next((kv.value for kv in status.values if kv.key == 'decision'), '')
        alert = decision if status.level == DiagnosticStatus.ERROR else None
        if alert is not None and alert == previous:
            episodes[-1].update(to_s=_t(t), reports=episodes[-1]['reports'] + 1)
        elif alert is not None:
            episodes.append({'reason': alert, 'from_s': _t(t), 'to_s': _t(t), 'reports': 1})
        previous = alert
    return episodes


def alert_messages(reports: Sequence[tuple[float, DiagnosticStatus]]) -> list[str]:
    """Each distinct message of the controller's ERROR reports, at its first data time:
    why the alerts of `alerts` were raised, for a failure message."""
    first: dict[str, float] = {}
    for t, status in reports:
        if status.level == DiagnosticStatus.ERROR:
            first.setdefault(status.message, t)
    return [f'{_t(t):7.2f} s {message}' for message, t in first.items()]


def _wheel_track(bag: Path) -> WheelTrack:
    """The wheel's road position over data time, from the bag's samples."""
    return WheelTrack([WheelSamples(
        header=Header(stamp=TimeMsg(sec=m.header.stamp.sec, nanosec=m.header.stamp.nanosec)),
        first_sequence=m.first_sequence, sample_rate=m.sample_rate, speed=m.speed.tolist())
        for m in _bag_messages(bag, SAMPLES)])


def truth_coverage(recording: Recording, truth: np.ndarray) -> dict[str, float | None]:
    """Where the relay put material against the drive's true μ, in road metres, with the
    spreader `wheel_to_spreader_m` behind the wheel and `response_s` late: the coverage of
    the low friction the law must treat (true μ below mu_on_below where the wheel passed
    it with a fresh pavement temperature; every bag is at 10 °F), and the waste, material
    on road whose true μ is not below mu_on_below."""
    law = controller_defaults()
    behind, response = law['wheel_to_spreader_m'], law['response_s']
    track = _wheel_track(recording.bag)
    t = track.t0 + np.arange(len(truth)) / track.rate
    x = track.position(t)
    pavement = np.array(sorted(_seconds(m.header.stamp) for m in
                               _bag_messages(recording.bag, PAVEMENT)))
    newest = np.searchsorted(pavement, t, side='right') - 1
    fresh = (newest >= 0) & (t - pavement[np.maximum(newest, 0)]
                             <= law['max_temperature_age_s'])
    treated, end_m = spreader_treated(track, recording.messages[STATE], behind, response)
    low = truth < law['mu_on_below']

    def on_road(inside: np.ndarray) -> Coverage:
        road = [(a, min(b, end_m)) for a, b in intervals_where(x, inside) if a < end_m]
        return Coverage.of(road, treated)

    required, wasted = on_road(low & fresh), on_road(low)
    driven = end_m - float(x[0])
    return {'driven_m': round(driven, 1), 'low_friction_m': round(required.low_friction_m, 1),
            'treated_m': round(required.treated_m, 1),
            'coverage': None if math.isnan(required.coverage) else round(required.coverage, 3),
            'waste': round(wasted.waste, 3),
            'high_friction_treated_share': round(
                (wasted.treated_m - wasted.treated_low_m) / driven, 4)}


def key_metrics(recording: Recording) -> dict[str, Any]:
    """The readable summary of a replay that a golden file keeps."""
    messages = recording.messages
    estimates = messages[ESTIMATE]
    rate_hz = estimates[0].sample_rate
    truth = _truth(recording.bag)
    reports = controller_reports(messages[DIAGNOSTICS])
    states = messages[STATE]
    return {
        'counts': {
            SAMPLES: recording.published[SAMPLES],
            PAVEMENT: recording.published.get(PAVEMENT, 0),
            ESTIMATE: len(estimates),
            EVENT: len(messages[EVENT]),
            COMMAND: len(messages[COMMAND]),
            STATE: len(states),
            f'{DIAGNOSTICS} (controller_node)': len(reports),
        },
        'decisions': decisions(messages[EVENT], rate_hz),
        'mu_segments': mu_segments(truth, _estimated_mu(estimates, len(truth)), rate_hz),
        'applicator_edges': applicator_edges(messages[COMMAND]),
        'relay_edges': relay_edges(states),
        'relay_ended_off': not states[-1].applicator_on,
        'alerts': alerts(reports),
        'truth': truth_coverage(recording, truth),
    }


# --- comparison ------------------------------------------------------------------------
def _close(a: float | None, b: float | None, tolerance: float) -> bool:
    if a is None or b is None:
        return a is b
    return abs(a - b) <= tolerance + 1e-9


def _same(metric: str, old: dict, new: dict) -> bool:
    """Whether two items of a list metric agree within the metric's tolerances."""
    if metric == 'decisions':
        exact = ('sequence', 'change_sequence', 'low_friction')
        return all(old.get(k) == new.get(k) for k in exact) \
            and _close(old['mu_before'], new['mu_before'], MU_TOLERANCE) \
            and _close(old['mu_after'], new['mu_after'], MU_TOLERANCE)
    if metric == 'mu_segments':
        return (old['from_s'], old['to_s'], old['mu_true']) \
            == (new['from_s'], new['to_s'], new['mu_true']) \
            and _close(old['mu_mean'], new['mu_mean'], MU_TOLERANCE)
    if metric == 'alerts':
        return old['reason'] == new['reason'] \
            and _close(old['from_s'], new['from_s'], ALERT_TOLERANCE_S) \
            and _close(old['to_s'], new['to_s'], ALERT_TOLERANCE_S)
    exact = {k: v for k, v in old.items() if k != 'time_s'}  # the edges
    return exact == {k: v for k, v in new.items() if k != 'time_s'} \
        and _close(old['time_s'], new['time_s'], EDGE_TOLERANCE_S)


def _describe(metric: str, item: dict) -> str:
    if metric == 'decisions':
        level = 'low' if item['low_friction'] else 'high'
        return (f'sample {item["sequence"]} ({item["time_s"]:.2f} s, crossed at '
                f'{item.get("change_sequence", "?")}): {level} friction, '
                f'mu {item["mu_before"]:.3f} -> {item["mu_after"]:.3f}')
    if metric == 'mu_segments':
        mean = 'none valid' if item['mu_mean'] is None else f'{item["mu_mean"]:.3f}'
        return (f'{item["from_s"]:.2f}-{item["to_s"]:.2f} s, true mu {item["mu_true"]:.3f}:'
                f' mean {mean}')
    if metric == 'alerts':
        return (f'{item["reason"]} from {item["from_s"]:.2f} s to {item["to_s"]:.2f} s '
                f'({item["reports"]} reports)')
    if metric == 'applicator_edges':
        late = ', late' if item['late'] else ''
        return (f'{"ON " if item["apply"] else "OFF"} at {item["time_s"]:.2f} s '
                f'({item["reason"]}{late})')
    return f'{"ON " if item["applicator_on"] else "OFF"} at {item["time_s"]:.2f} s'


def _aligned(metric: str, old: Sequence[dict], new: Sequence[dict]) -> list[tuple[str, dict]]:
    """Both lists as one, each item marked ' ' (in both), '-' (old only) or '+' (new
    only): the longest common subsequence under the metric's tolerances."""
    n, m = len(old), len(new)
    common = [[0] * (m + 1) for _ in range(n + 1)]
    for i in range(n - 1, -1, -1):
        for j in range(m - 1, -1, -1):
            common[i][j] = common[i + 1][j + 1] + 1 if _same(metric, old[i], new[j]) \
                else max(common[i + 1][j], common[i][j + 1])
    marked: list[tuple[str, dict]] = []
    i = j = 0
    while i < n or j < m:
        if i < n and j < m and _same(metric, old[i], new[j]):
            marked.append((' ', new[j]))
            i, j = i + 1, j + 1
        elif j == m or (i < n and common[i + 1][j] >= common[i][j + 1]):
            marked.append(('-', old[i]))
            i += 1
        else:
            marked.append(('+', new[j]))
            j += 1
    return marked


def _count_differs(topic: str, old: int, new: int) -> bool:
    if topic in COUNTED_EXACTLY:
        return old != new
    return not max(old, 1) / TIMER_COUNT_RATIO <= new <= TIMER_COUNT_RATIO * max(old, 1)


def compare(golden: Mapping[str, Any], metrics: Mapping[str, Any]) -> list[str]:
    """The differences of `metrics` from `golden` beyond the tolerances, as readable lines
    (empty when they agree): per metric, '-' for the golden's, '+' for the new values."""
    lines: list[str] = []
    old_counts, new_counts = golden['counts'], metrics['counts']
    counts = [f'  {topic}: {old_counts.get(topic)} -> {new_counts.get(topic)}'
              for topic in dict.fromkeys([*old_counts, *new_counts])
              if topic not in old_counts or topic not in new_counts
              or _count_differs(topic, old_counts[topic], new_counts[topic])]
    if counts:
        lines += ['counts (messages per topic):', *counts]
    for metric in ('decisions', 'mu_segments', 'applicator_edges', 'relay_edges', 'alerts'):
        marked = _aligned(metric, golden[metric], metrics[metric])
        if any(mark != ' ' for mark, _ in marked):
            lines.append(f'{metric}: {len(golden[metric])} in the golden, '
                         f'{len(metrics[metric])} now')
            lines += [f'  {mark} {_describe(metric, item)}' for mark, item in marked]
    if golden['relay_ended_off'] != metrics['relay_ended_off']:
        lines.append(f'relay_ended_off: {golden["relay_ended_off"]} -> '
                     f'{metrics["relay_ended_off"]}')
    return lines


def golden_path(name: str) -> Path:
    return GOLDEN_DIR / f'{name}.yaml'


GOLDEN_HEADER = """\
# Key metrics of tests/regression/bags/{name} replayed through the graph; times in data s.
# Written by `python tests/regression/regenerate.py --only {name}`, not by hand.
"""


def load_golden(name: str) -> dict[str, Any]:
    return yaml.safe_load(golden_path(name).read_text(encoding='utf-8'))


def write_golden(name: str, metrics: Mapping[str, Any]) -> Path:
    path = golden_path(name)
    path.parent.mkdir(exist_ok=True)
    path.write_text(GOLDEN_HEADER.format(name=name)
                    + yaml.safe_dump(dict(metrics), sort_keys=False), encoding='utf-8')
    return path


def replay_note(recording: Recording) -> str:
    """One line on how a replay went: its speed and how far the graph fell behind."""
    return (f'{recording.bag.name}: {recording.data_s:.1f} s of data in '
            f'{recording.play_wall_s:.1f} s at rate factor {recording.rate_factor:g} '
            f'({recording.data_s / recording.play_wall_s:.1f}× real time), clock ahead of '
            f'the estimates by {recording.max_lag_s:.3f} s at most')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('name', help=f'{", ".join(b.name for b in BAGS)}, or a bag directory')
    parser.add_argument('--rate', type=float, default=RATE_FACTOR,
                        help='rate factor of the player (default 0: as fast as the graph)')
    parser.add_argument('--no-lockstep', action='store_true',
                        help=f'Fast DDS defaults instead of {LOCKSTEP_PROFILE.name}')
    args = parser.parse_args()
    bag = Path(args.name) if Path(args.name).is_dir() else bag_named(args.name).path
    recording = replay(bag, rate_factor=args.rate, lockstep=not args.no_lockstep)
    metrics = key_metrics(recording)
    print(yaml.safe_dump(metrics, sort_keys=False))
    print(replay_note(recording))
    if golden_path(bag.name).is_file():
        differences = compare(load_golden(bag.name), metrics)
        print('\n'.join(differences) if differences else 'as the golden file')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

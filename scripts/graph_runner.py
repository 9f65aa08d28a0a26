"""Run the whole snowplow graph on a simulated drive and measure where material landed.

Shared by the end-to-end test and the applicator coverage benchmark. `run_graph` starts
the friction nodes, the RoadWatch driver on a simulated sensor (a real pty), the
controller and the relay, waits until the graph is matched, then starts `daq_node` on
the scenario (its sim source streams in real time from the moment it starts), records
what the graph publishes and stops every node with SIGINT. `spreader_coverage` turns the
recording into road coordinates: the wheel's position is the integral of the sampled
speed over the sample stamps, the spreader is `wheel_to_spreader_m` behind it, and
material lands `response_s` after the relay switched.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math
from pathlib import Path
import subprocess
import time

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Temperature
import yaml

from applicator_control.qos import COMMAND_QOS, EVENT_QOS, STATE_QOS
from daq_driver.route_features import surface_mu
from daq_driver.scenario import load_scenario
from daq_driver.units import mph_to_mps
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    SurfaceChangeEvent,
    WheelSamples,
)
from roadwatch_driver.simulator import RoadWatchSimulator
from roadwatch_driver.temperature_units import fahrenheit_to_celsius

from node_processes import interrupt, start, wait_until
from snowplow_graph import GRAPH
from topic_probe import TopicProbe

DAQ = ('daq_driver', 'daq_node')
NODES = tuple(node for node in GRAPH if node != DAQ)
"""The graph apart from daq_node, which is started once they are matched."""

SAMPLES = '/friction_wheel/samples'
STATE = '/applicator/state'
COMMAND = '/applicator/command'
EVENT = '/friction/surface_event'
PAVEMENT = '/roadwatch/pavement_temperature'
DIAGNOSTICS = '/diagnostics'

MATCHED_TOPICS = {
    # topic: (publishers, subscribers) the graph needs before data may flow
    SAMPLES: (0, 3),                         # steering compensation, controller, recorder
    '/friction_wheel/compensated': (1, 1),
    '/friction/estimate': (1, 2),            # change detector, controller
    EVENT: (1, 2),                           # controller, recorder
    PAVEMENT: (1, 2),                        # controller, recorder
    COMMAND: (1, 2),                         # relay, recorder
    STATE: (1, 1),
}
SETTLE_S = 1.0
"""s after the graph looks matched from here, so every node has matched its peers too."""
LEAD_IN_S = 4.0
"""s of extra road before a scenario's first stretch: a new DDS participant can take
up to a few seconds (the others' announcement period) to be matched by everyone."""


@dataclass(frozen=True)
class Stretch:
    """A length of road of one surface (daq_driver surface names)."""

    surface: str
    length_m: float


def write_scenario(path: Path, speed_mph: float, stretches: Sequence[Stretch], *, seed: int,
                   lead_in_s: float = LEAD_IN_S, transition_m: float = 2.0) -> Path:
    """A constant-speed scenario over `stretches`, `transition_m` between surfaces.

    The first stretch is lengthened by `lead_in_s` of driving: the sim source streams
    from the moment daq_node starts, before discovery has matched it with every node.
    """
    lead_in_m = lead_in_s * mph_to_mps(speed_mph)
    surfaces = [{'surface': s.surface, 'length_m': s.length_m + (0.0 if i else lead_in_m)}
                for i, s in enumerate(stretches)]
    for surface in surfaces[1:]:
        surface['transition_m'] = transition_m
    scenario = {
        'name': path.stem, 'seed': seed, 'speed_unit': 'mph', 'speed': {'constant': speed_mph},
        'route_length_m': sum(s['length_m'] for s in surfaces), 'roughness': 'average',
        'surfaces': surfaces,
    }
    path.write_text(yaml.safe_dump(scenario, sort_keys=False), encoding='utf-8')
    return path


def controller_defaults() -> dict[str, object]:
    """The installed controller_node parameter defaults (config/controller.yaml)."""
    path = Path(get_package_share_directory('applicator_control')) / 'config' / 'controller.yaml'
    return yaml.safe_load(path.read_text(encoding='utf-8'))['controller_node']['ros__parameters']


@dataclass
class GraphRun:
    """What the graph published during one drive, and how its nodes ended."""

    samples: list[WheelSamples]
    states: list[ApplicatorState]
    commands: list[ApplicationCommand]
    events: list[SurfaceChangeEvent]
    pavement: list[Temperature]
    controller_status: dict[str, str]
    exits: dict[str, tuple[int, str]]


def _status_values(arrays: list[DiagnosticArray], prefix: str) -> dict[str, str]:
    for array in reversed(arrays):
        for status in array.status:
            if status.name.startswith(prefix):
                return {kv.key: kv.value for kv in status.values}
    return {}


def run_graph(scenario: Path, pavement_f: float, workdir: Path, *, timeout_s: float = 120.0,
              tail_s: float = 2.5) -> GraphRun:
    """Drive `scenario` through the running graph at `pavement_f` °F pavement temperature.

    Returns once the DAQ has sent the whole scenario and `tail_s` more seconds have passed
    (the controller reports once a second). Raises RuntimeError when a node exits early
    or the graph does not come up.
    """
    link = str(workdir / 'roadwatch')
    procs: dict[str, subprocess.Popen] = {}
    with RoadWatchSimulator(pavement_temperature_c=fahrenheit_to_celsius(pavement_f),
                            link_path=link), TopicProbe('graph_recorder') as probe:
        probe.record(SAMPLES, WheelSamples, qos_profile_sensor_data)
        probe.record(STATE, ApplicatorState, STATE_QOS)
        probe.record(COMMAND, ApplicationCommand, COMMAND_QOS)
        probe.record(EVENT, SurfaceChangeEvent, EVENT_QOS)
        probe.record(PAVEMENT, Temperature, qos_profile_sensor_data)
        probe.record(DIAGNOSTICS, DiagnosticArray, 50)
        try:
            for package, name in NODES:
                args = ['--ros-args', '-p', f'port:={link}'] if name == 'roadwatch_node' else []
                procs[name] = start(package, name, *args)
            _wait(procs, lambda: _matched(probe) and bool(probe.messages(PAVEMENT))
                  and bool(probe.messages(STATE)), 60.0, 'the graph to match')
            time.sleep(SETTLE_S)
            procs[DAQ[1]] = start(*DAQ, '--ros-args', '-p', f'sim.scenario:={scenario}')
            expected = _sample_count(scenario)
            _wait(procs, lambda: _received(probe) >= expected or _quiet(probe, 2.0),
                  timeout_s, f'{expected} samples')
            time.sleep(tail_s)
            recorded = {topic: probe.messages(topic) for topic in
                        (SAMPLES, STATE, COMMAND, EVENT, PAVEMENT, DIAGNOSTICS)}
        finally:
            exits = {name: interrupt(proc) for name, proc in procs.items()}
    return GraphRun(
        samples=recorded[SAMPLES], states=recorded[STATE], commands=recorded[COMMAND],
        events=recorded[EVENT], pavement=recorded[PAVEMENT],
        controller_status=_status_values(recorded[DIAGNOSTICS], 'controller_node'),
        exits=exits)


def _wait(procs: dict[str, subprocess.Popen], ready: Callable[[], bool], timeout_s: float,
          what: str) -> None:
    """Wait for `ready`; fail at once, with its output, if any node has exited."""
    def done_or_dead() -> bool:
        return ready() or any(p.poll() is not None for p in procs.values())

    if not wait_until(done_or_dead, timeout_s):
        raise RuntimeError(f'timed out after {timeout_s:g} s waiting for {what}')
    dead = {n: p for n, p in procs.items() if p.poll() is not None}
    if dead:
        outputs = '\n'.join(f'--- {n} exited with {p.returncode}:\n{p.communicate()[0]}'
                            for n, p in dead.items())
        raise RuntimeError(f'node(s) exited while waiting for {what}:\n{outputs}')


def _matched(probe: TopicProbe) -> bool:
    graph = probe.node
    return all(graph.count_publishers(topic) >= pubs and graph.count_subscribers(topic) >= subs
               for topic, (pubs, subs) in MATCHED_TOPICS.items())


def _sample_count(scenario: Path) -> int:
    """Samples of a constant-speed scenario (as `write_scenario` writes them)."""
    loaded = load_scenario(scenario)
    return math.floor(loaded.route_length_m / loaded.speed.speeds_mps[0]
                      * loaded.sample_rate_hz)


def _received(probe: TopicProbe) -> int:
    batches = probe.messages(SAMPLES)
    if not batches:
        return 0
    return batches[-1].first_sequence + len(batches[-1].speed)


def _quiet(probe: TopicProbe, seconds: float) -> bool:
    timed = probe.timed_messages(SAMPLES)
    return bool(timed) and time.monotonic() - timed[-1][0] > seconds


# --- analysis ---------------------------------------------------------------------------
def _seconds(stamp: TimeMsg) -> float:
    return Time.from_msg(stamp).nanoseconds * 1e-9


class WheelTrack:
    """The friction wheel's road position as a function of ROS time, from the samples.

    Samples are placed by sequence number at the DAQ's stamps (first sample of a batch
    plus index / rate), and the position integrates their speed (trapezoid rule), so
    samples lost in transport are bridged; before the first and after the last recorded
    sample the truck moves on at the speed of that sample.
    """

    def __init__(self, batches: Sequence[WheelSamples]) -> None:
        if not batches:
            raise ValueError('no wheel samples were recorded')
        rate = batches[0].sample_rate
        seq = np.concatenate([b.first_sequence + np.arange(len(b.speed)) for b in batches])
        speed = np.concatenate([np.asarray(b.speed) for b in batches])
        # stamp of sample 0: every batch gives it, the DAQ's clock is one line
        zero = np.array([_seconds(b.header.stamp) - b.first_sequence / rate for b in batches])
        seq, first = np.unique(seq, return_index=True)
        speed = speed[first]
        self.rate = rate
        self.t0 = float(np.median(zero))
        self.stamp_spread_s = float(zero.max() - zero.min())
        self.time_s = self.t0 + seq / rate
        step = 0.5 * (speed[1:] + speed[:-1]) * np.diff(self.time_s)
        # sample 0 is at road position 0: samples lost before the first one moved it on
        start = speed[0] * seq[0] / rate
        self.position_m = start + np.concatenate(([0.0], np.cumsum(step)))
        self._speed = speed

    def position(self, t: float | np.ndarray) -> np.ndarray:
        """Wheel road position (m) at ROS time(s) `t` (s)."""
        t = np.asarray(t, float)
        x = np.interp(t, self.time_s, self.position_m)
        before, after = t < self.time_s[0], t > self.time_s[-1]
        x = np.where(before, self.position_m[0] + self._speed[0] * (t - self.time_s[0]), x)
        return np.where(after, self.position_m[-1] + self._speed[-1] * (t - self.time_s[-1]),
                        x)

    def time_at(self, position_m: float) -> float:
        """ROS time (s) at which the wheel reached `position_m` (the inverse of position)."""
        if position_m < self.position_m[0]:
            return float(self.time_s[0] - (self.position_m[0] - position_m) / self._speed[0])
        if position_m > self.position_m[-1]:
            return float(self.time_s[-1] + (position_m - self.position_m[-1]) / self._speed[-1])
        return float(np.interp(position_m, self.position_m, self.time_s))


Intervals = list[tuple[float, float]]


def _length(intervals: Intervals) -> float:
    return sum(b - a for a, b in intervals)


def _overlap(first: Intervals, second: Intervals) -> float:
    return sum(max(0.0, min(b, d) - max(a, c)) for a, b in first for c, d in second)


def low_friction_road(scenario: Path, mu_threshold: float, step_m: float = 0.01) -> Intervals:
    """Road intervals (m) where the scenario's true μ is below `mu_threshold`."""
    loaded = load_scenario(scenario)
    x = np.arange(0.0, loaded.route_length_m + step_m / 2, step_m)
    low = np.concatenate(([False], surface_mu(x, loaded.surfaces) < mu_threshold, [False]))
    edges = np.flatnonzero(np.diff(low.astype(np.int8)))
    return [(float(x[a]), float(x[b - 1])) for a, b in zip(edges[::2], edges[1::2],
                                                            strict=True)]


def relay_on_intervals(states: Sequence[ApplicatorState]) -> list[tuple[float, float]]:
    """ROS time intervals (s) during which the relay made the applicator spread."""
    intervals: list[tuple[float, float]] = []
    on_since: float | None = None
    ordered = sorted(states, key=lambda s: _seconds(s.header.stamp))
    for state in ordered:
        t = _seconds(state.header.stamp)
        if state.applicator_on and on_since is None:
            on_since = t
        elif not state.applicator_on and on_since is not None:
            intervals.append((on_since, t))
            on_since = None
    if on_since is not None:
        intervals.append((on_since, _seconds(ordered[-1].header.stamp)))
    return intervals


@dataclass(frozen=True)
class Coverage:
    """Where material landed relative to the low-friction road, all in road metres."""

    low_friction: Intervals
    treated: Intervals
    low_friction_m: float
    treated_m: float
    treated_low_m: float

    @property
    def coverage(self) -> float:
        """Share of the low-friction road that received material (nan without any)."""
        return self.treated_low_m / self.low_friction_m if self.low_friction_m else math.nan

    @property
    def waste(self) -> float:
        """Share of the treated length that was high-friction road (0 if nothing treated)."""
        return (self.treated_m - self.treated_low_m) / self.treated_m if self.treated_m else 0.0


def spreader_coverage(run: GraphRun, scenario: Path, wheel_to_spreader_m: float,
                      response_s: float, mu_threshold: float) -> Coverage:
    """Material on the road: spreader position `response_s` after each relay edge."""
    track = WheelTrack(run.samples)
    treated = [(float(track.position(on + response_s)) - wheel_to_spreader_m,
                float(track.position(off + response_s)) - wheel_to_spreader_m)
               for on, off in relay_on_intervals(run.states)]
    low = low_friction_road(scenario, mu_threshold)
    return Coverage(low, treated, _length(low), _length(treated), _overlap(treated, low))


MATCH_WINDOW_S = 2.0
"""A decision up to this long after a true edge of its direction belongs to that edge."""


@dataclass(frozen=True)
class DetectorEdge:
    """One low-friction decision of the change detector against the true road edge.

    `road_edge_m` is None for a spurious decision (no true edge of its direction in the
    `MATCH_WINDOW_S` before it); the delays are then NaN.
    """

    low_friction: bool
    wheel_m: float
    road_edge_m: float | None
    decision_delay_s: float
    """From the wheel crossing the true edge to the sample the decision holds from."""
    crossing_error_s: float
    """The detector's estimated crossing time minus the true one."""


def detector_edges(run: GraphRun, low_friction: Intervals) -> list[DetectorEdge]:
    """Each decision event, paired with the true edge (μ threshold crossing) it reacts to."""
    track = WheelTrack(run.samples)
    edges: list[DetectorEdge] = []
    for event in sorted(run.events, key=lambda e: e.sequence):
        decided = track.t0 + event.sequence / track.rate
        crossed = track.t0 + event.change_sequence / track.rate
        true_edges = [a if event.low_friction else b for a, b in low_friction]
        recent = [x for x in true_edges if 0.0 <= decided - track.time_at(x) <= MATCH_WINDOW_S]
        wheel_m = float(track.position(decided))
        if not recent:
            edges.append(DetectorEdge(event.low_friction, wheel_m, None, math.nan, math.nan))
            continue
        true_time = track.time_at(recent[-1])
        edges.append(DetectorEdge(event.low_friction, wheel_m, recent[-1],
                                  decided - true_time, crossed - true_time))
    return edges


def late_command_latencies(run: GraphRun) -> list[float]:
    """s from the detector's decision sample to each late command edge it caused.

    A late edge is released at once, so this is the graph's own reaction time: batching,
    the friction nodes, DDS and the controller's control period.
    """
    track = WheelTrack(run.samples)
    decisions = sorted((track.t0 + e.sequence / track.rate, e.low_friction) for e in run.events)
    latencies: list[float] = []
    previous = False
    for command in sorted(run.commands, key=lambda c: _seconds(c.header.stamp)):
        if command.apply != previous and command.late:
            issued = _seconds(command.header.stamp)
            causes = [t for t, low in decisions if low == command.apply and t <= issued]
            if causes:
                latencies.append(issued - causes[-1])
        previous = command.apply
    return latencies

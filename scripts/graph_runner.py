"""Run the whole snowplow graph on a simulated drive and measure where material landed.

Shared by the demo, the end-to-end test and the applicator coverage benchmark.
`SimulatedDrive` starts the friction nodes, the RoadWatch driver on a simulated sensor (a
real pty), the controller and the relay, waits until the graph is matched, then starts
`daq_node` on the scenario (its sim source streams in real time from the moment it
starts), records what the graph publishes and stops every node with SIGINT; `run_graph`
drives a whole scenario that way. The analysis turns the recording into road
coordinates: the wheel's position is the integral of the sampled speed over the sample
stamps, the spreader is `wheel_to_spreader_m` behind it, and material lands `response_s`
after the relay switched.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
import itertools
import math
from pathlib import Path
import time
from types import TracebackType
from typing import Any

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from sensor_msgs.msg import Temperature
import yaml

from applicator_control.qos import COMMAND_QOS, DECISION_QOS, ESTIMATE_QOS, EVENT_QOS, STATE_QOS
from daq_driver.route_features import surface_mu
from daq_driver.scenario import load_scenario
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    SurfaceChangeEvent,
    WheelSamples,
)
from roadwatch_driver.simulator import DEFAULT_RATE_HZ, RoadWatchSimulator
from snowplow_runtime.units import fahrenheit_to_celsius, mph_to_mps

from node_processes import NodeProcess, finish, interrupt, start, wait_until
from snowplow_graph import GRAPH, VEHICLE_INPUTS
from topic_probe import TopicProbe

DAQ = ('daq_driver', 'daq_node')
NODES = tuple(node for node in GRAPH if node != DAQ)
"""The graph apart from daq_node, which is started once they are matched."""

SAMPLES = '/friction_wheel/samples'
ESTIMATE = '/friction/estimate'
STATE = '/applicator/state'
COMMAND = '/applicator/command'
EVENT = '/friction/surface_event'
DECISION = '/friction/decision'
PAVEMENT = '/roadwatch/pavement_temperature'
DIAGNOSTICS = '/diagnostics'

RECORDED = {
    # topic: (type, QoS) of everything SimulatedDrive records
    SAMPLES: (WheelSamples, qos_profile_sensor_data),
    ESTIMATE: (FrictionEstimate, ESTIMATE_QOS),
    STATE: (ApplicatorState, STATE_QOS),
    COMMAND: (ApplicationCommand, COMMAND_QOS),
    EVENT: (SurfaceChangeEvent, EVENT_QOS),
    DECISION: (FrictionDecision, DECISION_QOS),
    PAVEMENT: (Temperature, qos_profile_sensor_data),
    DIAGNOSTICS: (DiagnosticArray, 50),
}
MATCHED_TOPICS = {
    # topic: (publishers, subscribers) the graph needs before data may flow
    SAMPLES: (0, 3),                         # steering compensation, controller, recorder
    '/friction_wheel/compensated': (1, 1),
    ESTIMATE: (1, 3),                        # change detector, controller, recorder
    EVENT: (1, 1),                           # recorder
    DECISION: (1, 2),                        # controller, recorder
    PAVEMENT: (1, 2),                        # controller, recorder
    COMMAND: (1, 2),                         # relay, recorder
    STATE: (1, 1),
}
SETTLE_S = 1.0
"""s after the graph looks matched from here, so every node has matched its peers too."""
LEAD_IN_S = 4.0
"""s of extra road before a scenario's first stretch: a new DDS participant can take
up to a few seconds (the others' announcement period) to be matched by everyone."""
TAIL_S = 2.5
"""s to keep recording after the DAQ's last sample (the controller reports once a second)."""
DAQ_ENDED = 'end of recorded data'
"""daq_node's /diagnostics message once its source has no more samples."""
JOIN_TIMEOUT_S = 30.0
"""s a node may take to join the graph before it is stopped anyway."""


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
    """What the graph published during one drive, and how its nodes ended.

    Recorded until every node had stopped, so `states[-1]` is the relay's final state.
    """

    samples: list[WheelSamples]
    estimates: list[FrictionEstimate]
    states: list[ApplicatorState]
    commands: list[ApplicationCommand]
    events: list[SurfaceChangeEvent]
    pavement: list[Temperature]
    controller_status: dict[str, str]
    exits: dict[str, tuple[int, str]]


def latest_status(arrays: Sequence[DiagnosticArray], prefix: str) -> DiagnosticStatus | None:
    """The newest status in `arrays` whose name starts with `prefix` (None: none yet)."""
    for array in reversed(arrays):
        for status in array.status:
            if status.name.startswith(prefix):
                return status
    return None


def latest_values(arrays: Sequence[DiagnosticArray], prefix: str) -> dict[str, str]:
    """The key/value pairs of ``latest_status(arrays, prefix)`` ({} while there is none)."""
    status = latest_status(arrays, prefix)
    return {} if status is None else {kv.key: kv.value for kv in status.values}


class NodeExitError(RuntimeError):
    """A node of the graph exited while the drive was running."""


class SimulatedDrive:
    """The graph on a simulated drive; a context manager.

    Entering starts the RoadWatch simulator, a recorder and every node but daq_node;
    `start_daq` waits for the graph to match and starts daq_node on the scenario; leaving
    stops every node (SIGINT, SIGKILL after a timeout) and keeps the recording and the
    nodes' exit codes and output in `run`. Waits end early once `stop_requested()`.
    `parameters` adds `name:=value` settings per node; `restart` starts a node again;
    the simulated sensor sends `roadwatch_rate_hz` frames a second. With `vehicle_sims`
    the simulated J1939 bus and GNSS receiver (VEHICLE_INPUTS, `simulate`) drive the same
    scenario, started just before daq_node so that the three begin it together.
    """

    def __init__(self, scenario: Path, pavement_f: float, workdir: Path, *,
                 stop_requested: Callable[[], bool] = lambda: False,
                 parameters: Mapping[str, Sequence[str]] | None = None,
                 roadwatch_rate_hz: float = DEFAULT_RATE_HZ,
                 vehicle_sims: bool = False) -> None:
        self.scenario = scenario
        self._vehicle_sims = VEHICLE_INPUTS if vehicle_sims else ()
        self.stop_requested = stop_requested
        self.run: GraphRun | None = None
        self._link = str(workdir / 'roadwatch')
        self._parameters = {
            'roadwatch_node': [f'port:={self._link}'], DAQ[1]: [f'sim.scenario:={scenario}'],
            **{name: ['simulate:=true', f'sim.scenario:={scenario}']
               for _, name in VEHICLE_INPUTS}}
        for name, settings in (parameters or {}).items():
            self._parameters[name] = [*self._parameters.get(name, []), *settings]
        self._procs: dict[str, NodeProcess] = {}
        self._simulator = RoadWatchSimulator(
            pavement_temperature_c=fahrenheit_to_celsius(pavement_f), rate_hz=roadwatch_rate_hz,
            link_path=self._link)
        self._probe: TopicProbe | None = None

    def __enter__(self) -> SimulatedDrive:
        self._simulator.start()
        try:
            self._probe = TopicProbe('graph_recorder')
            for topic, (msg_type, qos) in RECORDED.items():
                self._probe.record(topic, msg_type, qos)
            for package, name in NODES:
                self._procs[name] = self._start(package, name)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        try:
            if self._probe is not None:
                # A node interrupted before rclpy has set up its signal handling would die
                # of KeyboardInterrupt: let every live node join the graph first.
                wait_until(self._all_joined, JOIN_TIMEOUT_S)
            # the source first, the relay (whose final state is OFF) last
            order = [*(name for _, name in self._vehicle_sims), DAQ[1],
                     *(name for _, name in NODES)]
            exits = {name: interrupt(self._procs[name]) for name in order if name in self._procs}
            if self._probe is not None:
                recorded = {topic: self._probe.messages(topic) for topic in RECORDED}
                self.run = GraphRun(
                    samples=recorded[SAMPLES], estimates=recorded[ESTIMATE],
                    states=recorded[STATE], commands=recorded[COMMAND], events=recorded[EVENT],
                    pavement=recorded[PAVEMENT],
                    controller_status=latest_values(recorded[DIAGNOSTICS], 'controller_node'),
                    exits=exits)
            if isinstance(exc, NodeExitError):
                exc.add_note('\n'.join(f'--- {name} exited with {code}:\n{output}'
                                        for name, (code, output) in exits.items() if code))
        finally:
            if self._probe is not None:
                self._probe.close()
            self._simulator.stop()

    def _start(self, package: str, name: str, settings: Sequence[str] | None = None
               ) -> NodeProcess:
        settings = self._parameters.get(name, []) if settings is None else settings
        args = ['--ros-args', *itertools.chain.from_iterable(('-p', s) for s in settings)]
        return start(package, name, *(args if settings else []))

    @property
    def simulator(self) -> RoadWatchSimulator:
        """The simulated RoadWatch sensor the driver reads."""
        return self._simulator

    def process(self, name: str) -> NodeProcess:
        """The running (or last) process of node `name`."""
        return self._procs[name]

    def restart(self, name: str, *settings: str) -> NodeProcess:
        """Start node `name` again once its process has ended, with `settings` instead of
        its own when given; returns the new process."""
        old = self._procs[name]
        if old.poll() is None:
            raise RuntimeError(f'{name} is still running')
        finish(old)
        package = next(package for package, node in GRAPH if node == name)
        self._procs[name] = self._start(package, name, settings or None)
        return self._procs[name]

    def _all_joined(self) -> bool:
        joined = self.joined()
        return all(name in joined or proc.poll() is not None
                   for name, proc in self._procs.items())

    def joined(self) -> set[str]:
        """The started nodes that the ROS graph knows."""
        return set(self._probe.node.get_node_names()) & set(self._procs)

    def messages(self, topic: str) -> list[Any]:
        """Everything recorded on `topic` so far (one of RECORDED)."""
        return self._probe.messages(topic)

    def timed_messages(self, topic: str) -> list[tuple[float, Any]]:
        """(arrival time, message) of everything recorded on `topic` so far."""
        return self._probe.timed_messages(topic)

    def message_infos(self, topic: str) -> list[dict]:
        """The middleware's message info of everything recorded on `topic` so far."""
        return self._probe.message_infos(topic)

    def call(self, service_type: type, service: str, request: Any) -> Any:
        """Call a service of the graph from the recorder; returns the response."""
        return self._probe.call(service_type, service, request)

    def wait(self, ready: Callable[[], bool], timeout_s: float) -> bool:
        """Poll `ready` until it holds (True), or `timeout_s` passed or a stop was requested
        (False); raises NodeExitError as soon as a node exits."""
        def done() -> bool:
            return ready() or self.stop_requested() \
                or any(p.poll() is not None for p in self._procs.values())

        wait_until(done, timeout_s)
        exited = [name for name, proc in self._procs.items() if proc.poll() is not None]
        if exited:
            raise NodeExitError(f'node(s) exited unexpectedly: {", ".join(exited)}')
        return ready()

    def start_daq(self, timeout_s: float = 60.0) -> bool:
        """Wait until the graph is matched, then start daq_node on the scenario.

        Returns False, without starting it, when a stop was requested first; raises
        RuntimeError when the graph does not match within `timeout_s`.
        """
        if not self.wait(self._matched, timeout_s):
            if self.stop_requested():
                return False
            raise RuntimeError(f'timed out after {timeout_s:g} s waiting for the graph to match')
        self.wait(self.stop_requested, SETTLE_S)
        if self.stop_requested():
            return False
        for package, name in self._vehicle_sims:
            self._procs[name] = self._start(package, name)
        self._procs[DAQ[1]] = self._start(*DAQ)
        return True

    @property
    def daq_started(self) -> bool:
        """Whether daq_node has been started."""
        return DAQ[1] in self._procs

    def daq_ended(self) -> bool:
        """Whether daq_node has reported that its scenario is over."""
        status = latest_status(self.messages(DIAGNOSTICS), DAQ[1])
        return status is not None and status.message == DAQ_ENDED

    def _matched(self) -> bool:
        graph = self._probe.node
        return all(graph.count_publishers(topic) >= pubs
                   and graph.count_subscribers(topic) >= subs
                   for topic, (pubs, subs) in MATCHED_TOPICS.items()) \
            and bool(self.messages(PAVEMENT)) and bool(self.messages(STATE))


def run_graph(scenario: Path, pavement_f: float, workdir: Path, *, timeout_s: float = 120.0,
              tail_s: float = TAIL_S) -> GraphRun:
    """Drive `scenario` through the running graph at `pavement_f` °F pavement temperature.

    Returns once the DAQ has sent the whole scenario, `tail_s` more seconds have passed
    and every node has stopped. Raises RuntimeError when a node exits early or the graph
    does not come up.
    """
    with SimulatedDrive(scenario, pavement_f, workdir) as drive:
        drive.start_daq()
        if not drive.wait(drive.daq_ended, timeout_s):
            raise RuntimeError(f'timed out after {timeout_s:g} s waiting for the end of '
                               f'{scenario.name}')
        time.sleep(tail_s)
    assert drive.run is not None
    return drive.run


# --- analysis ---------------------------------------------------------------------------
def stamp_seconds(stamp: TimeMsg) -> float:
    """A message stamp as ROS time in s."""
    return Time.from_msg(stamp).nanoseconds * 1e-9


def per_sample(batches: Sequence[WheelSamples | FrictionEstimate],
               field: str) -> tuple[np.ndarray, np.ndarray]:
    """(sequence numbers, values of the per-sample array `field`) over `batches`."""
    if not batches:
        return np.zeros(0, np.int64), np.zeros(0)
    seq = np.concatenate([b.first_sequence + np.arange(len(getattr(b, field)))
                          for b in batches])
    return seq, np.concatenate([np.asarray(getattr(b, field), float) for b in batches])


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
        seq, speed = per_sample(batches, 'speed')
        # stamp of sample 0: every batch gives it, the DAQ's clock is one line
        zero = np.array([stamp_seconds(b.header.stamp) - b.first_sequence / rate for b in batches])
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


def intervals_where(x: np.ndarray, inside: np.ndarray) -> Intervals:
    """The intervals of the increasing positions `x` over which `inside` holds."""
    edges = np.flatnonzero(np.diff(np.r_[False, inside, False].astype(np.int8)))
    return [(float(x[a]), float(x[b - 1])) for a, b in zip(edges[::2], edges[1::2],
                                                            strict=True)]


def low_friction_road(scenario: Path, mu_threshold: float, end_m: float,
                      step_m: float = 0.01) -> Intervals:
    """Road intervals (m) up to `end_m` where the scenario's true μ is below `mu_threshold`."""
    loaded = load_scenario(scenario)
    x = np.arange(0.0, end_m + step_m / 2, step_m)
    return intervals_where(x, surface_mu(x, loaded.surfaces) < mu_threshold)


def relay_on_intervals(states: Sequence[ApplicatorState]) -> list[tuple[float, float]]:
    """ROS time intervals (s) during which the relay made the applicator spread."""
    intervals: list[tuple[float, float]] = []
    on_since: float | None = None
    ordered = sorted(states, key=lambda s: stamp_seconds(s.header.stamp))
    for state in ordered:
        t = stamp_seconds(state.header.stamp)
        if state.applicator_on and on_since is None:
            on_since = t
        elif not state.applicator_on and on_since is not None:
            intervals.append((on_since, t))
            on_since = None
    if on_since is not None:
        intervals.append((on_since, stamp_seconds(ordered[-1].header.stamp)))
    return intervals


@dataclass(frozen=True)
class Coverage:
    """Where material landed relative to the low-friction road, all in road metres."""

    low_friction: Intervals
    treated: Intervals
    low_friction_m: float
    treated_m: float
    treated_low_m: float

    @classmethod
    def of(cls, low_friction: Intervals, treated: Intervals) -> Coverage:
        """The coverage of the road intervals `low_friction` by the `treated` ones."""
        return cls(low_friction, treated, _length(low_friction), _length(treated),
                   _overlap(treated, low_friction))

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
    """Material on the road: spreader position `response_s` after each relay edge.

    Both the low-friction road and the treated road end where the spreader was at the
    DAQ's last sample: the end of the road the scenario measured.
    """
    treated, end_m = spreader_treated(WheelTrack(run.samples), run.states,
                                      wheel_to_spreader_m, response_s)
    return Coverage.of(low_friction_road(scenario, mu_threshold, end_m), treated)


def spreader_treated(track: WheelTrack, states: Sequence[ApplicatorState],
                     wheel_to_spreader_m: float, response_s: float) -> tuple[Intervals, float]:
    """The road (m) that got material while the relay's `states` were ON, up to where the
    spreader was at the last sample of `track`; and that end."""
    end_m = float(track.position_m[-1]) - wheel_to_spreader_m
    spread = [(float(track.position(on + response_s)) - wheel_to_spreader_m,
               float(track.position(off + response_s)) - wheel_to_spreader_m)
              for on, off in relay_on_intervals(states)]
    return [(a, min(b, end_m)) for a, b in spread if a < end_m], end_m


MATCH_WINDOW_S = 2.0
"""A decision up to this long after the wheel passed a true edge of its direction belongs
to that edge."""


@dataclass(frozen=True)
class RoadEdge:
    """Where the true μ crosses the low-friction threshold, in road metres.

    A decision of its direction made once the wheel is past `from_m`, and at most
    `MATCH_WINDOW_S` after it passed `at_m`, reacts to it; its delay counts from `at_m`.
    """

    low_friction: bool
    """True: into low friction."""
    from_m: float
    at_m: float


def threshold_edges(low_friction: Intervals) -> list[RoadEdge]:
    """The ends of the low-friction road intervals, each a point edge."""
    return sorted([RoadEdge(True, a, a) for a, _ in low_friction]
                  + [RoadEdge(False, b, b) for _, b in low_friction], key=lambda e: e.at_m)


def transition_edges(scenario: Path, mu_threshold: float) -> list[RoadEdge]:
    """The scenario's surface transitions across `mu_threshold`, each counted from its
    zone's start and timed at its midpoint."""
    edges: list[RoadEdge] = []
    for before, after in itertools.pairwise(load_scenario(scenario).surfaces):
        if (before.mu < mu_threshold) != (after.mu < mu_threshold):
            edges.append(RoadEdge(after.mu < mu_threshold, after.start_m,
                                  after.start_m + after.transition_m / 2))
    return edges


@dataclass(frozen=True)
class DetectorEdge:
    """One low-friction decision of the change detector against the true road edge.

    `road_edge_m` is None for a spurious decision (no true edge of its direction it could
    react to); the delays are then NaN.
    """

    low_friction: bool
    wheel_m: float
    time_s: float
    """s from the drive's first sample to the sample the decision holds from."""
    road_edge_m: float | None
    decision_delay_s: float
    """From the wheel passing the edge to the sample the decision holds from."""
    crossing_error_s: float
    """The detector's estimated crossing time minus the wheel's at the edge."""


def detector_edges(run: GraphRun, edges: Sequence[RoadEdge]) -> list[DetectorEdge]:
    """Each decision event, paired with the true edge (`edges`, by road order) it reacts to."""
    track = WheelTrack(run.samples)
    found: list[DetectorEdge] = []
    for event in sorted(run.events, key=lambda e: e.sequence):
        decided = track.t0 + event.sequence / track.rate
        crossed = track.t0 + event.change_sequence / track.rate
        wheel_m = float(track.position(decided))
        time_s = event.sequence / track.rate
        recent = [e for e in edges if e.low_friction == event.low_friction
                  and track.time_at(e.from_m) <= decided <= track.time_at(e.at_m) + MATCH_WINDOW_S]
        if not recent:
            found.append(DetectorEdge(event.low_friction, wheel_m, time_s, None, math.nan,
                                      math.nan))
            continue
        edge_time = track.time_at(recent[-1].at_m)
        found.append(DetectorEdge(event.low_friction, wheel_m, time_s, recent[-1].at_m,
                                  decided - edge_time, crossed - edge_time))
    return found


def late_command_latencies(run: GraphRun) -> list[float]:
    """s from the detector's decision sample to each late command edge it caused.

    A late edge is released at once, so this is the graph's own reaction time: batching,
    the friction nodes, DDS and the controller's control period.
    """
    track = WheelTrack(run.samples)
    decisions = sorted((track.t0 + e.sequence / track.rate, e.low_friction) for e in run.events)
    latencies: list[float] = []
    previous = False
    for command in sorted(run.commands, key=lambda c: stamp_seconds(c.header.stamp)):
        if command.apply != previous and command.late:
            issued = stamp_seconds(command.header.stamp)
            causes = [t for t, low in decisions if low == command.apply and t <= issued]
            if causes:
                latencies.append(issued - causes[-1])
        previous = command.apply
    return latencies

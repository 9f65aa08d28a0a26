"""Fault injection: the snowplow graph under faults ("Reliability under faults").

Most cases share one running graph (scripts/graph_runner.SimulatedDrive: every node from
the install, daq_node on a simulated drive over repeated dry and ice stretches at 10 °F,
so the applicator switches on and off all the time). Each case injects one fault, states
what the graph must do, and then checks, besides its own expectations:

* safety: the relay is never ON longer than the watchdog (plus one state period and the
  transport) after the controller last commanded ON (`relay_overruns`);
* no deadlock: every node keeps reporting on /diagnostics; the last case stops every node
  with SIGINT, each within `STOP_S`, exit code 0, no traceback;
* recovery: wheel samples, valid estimates and temperatures flow again and every node
  reports OK again (the controller's law decides on valid inputs);
* visibility: the status of the node that sees the fault goes WARN or ERROR with a
  message naming it, then back to OK.

The clock-jump cases run the controller and the relay alone on a /clock that the test
publishes (use_sim_time), first, before the shared graph starts.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Iterator, Sequence
import csv
from dataclasses import dataclass
import math
from pathlib import Path
import signal
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_runner import (
    COMMAND,
    DECISION,
    DIAGNOSTICS,
    ESTIMATE,
    PAVEMENT,
    SAMPLES,
    STATE,
    SimulatedDrive,
    Stretch,
    stamp_seconds,
    write_scenario,
)
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Temperature
from std_msgs.msg import Header
import yaml

from applicator_control.qos import COMMAND_QOS, DECISION_QOS, ESTIMATE_QOS, STATE_QOS
from daq_driver.scenario_export import main as export_scenario
from friction_msgs.msg import (
    ApplicationCommand,
    ApplicatorState,
    FrictionDecision,
    FrictionEstimate,
    WheelSamples,
)
from snowplow_runtime.units import fahrenheit_to_celsius

from node_processes import NodeProcess, interrupt, start, wait_until
from snowplow_graph import GRAPH
from topic_probe import TopicProbe

WATCHDOG_S = 1.0
"""relay_node's watchdog (its default)."""
LEASE_S = 0.5
"""controller_node's estimate_timeout_s and decision_timeout_s (their defaults): an ON's
lease ends that long after the newest estimate or decision it rests on."""
SLACK_S = 0.4
"""One relay state period (0.1 s) and the transport of a command, with margin."""
HEARTBEAT_S = 0.2
"""controller_node's heartbeat_period_s (its default): the longest gap between commands."""
HEARTBEAT_MARGIN = 1.5
"""... times this, for a heartbeat timer that fires late on a busy machine."""
STOP_S = 5.0
"""s a node may take to stop on SIGINT."""
TEMPERATURE_AGE_S = 2.0
"""The controller's max_temperature_age_s here (default 5 s), to keep the cases short."""
PAVEMENT_F = 10.0
SPEED_MPH = 30.0
ROAD = tuple(Stretch(surface, length) for _ in range(40)
             for surface, length in (('dry_asphalt', 110.0), ('ice', 90.0)))
"""Dry and ice every 15 s at 30 mph, 10 min of driving: longer than the whole module."""
FAST_REPORTS = ['diagnostics_period_s:=0.5']
PARAMETERS = {
    'steering_compensation_node': FAST_REPORTS,
    'filter_node': FAST_REPORTS,
    'change_detector_node': FAST_REPORTS,
    'roadwatch_node': [*FAST_REPORTS, 'stale_timeout_s:=1.0', 'rejected_window_s:=2.0'],
    'controller_node': [f'max_temperature_age_s:={TEMPERATURE_AGE_S}'],
    'relay_node': [f'watchdog_s:={WATCHDOG_S}'],
}
NAMES = [name for _, name in GRAPH]
LAW = 'controller_node: applicator control law'
RELAY_FEEDBACK = 'controller_node: relay feedback'
FAULT_TIMEOUT_S = 5.0
"""s, after the fault's time, within which its status must have been reported."""
RECOVERY_S = 20.0
"""s within which a restarted node must have joined and every status be OK again."""


# --- checks shared by every case ------------------------------------------------------
def relay_overruns(states: Sequence[ApplicatorState], commands: Sequence[ApplicationCommand],
                   infos: Sequence[dict]) -> list[float]:
    """Stamps of ON states later than watchdog + slack after the last ON command.

    The relay and the controller stamp on the same host's clock, unlike the arrival times
    at a busy recorder, whose executor may take one topic's messages late. The recorder
    can also miss commands: a restarted controller may be matched by the relay before it
    is by the recorder. The publisher's sequence numbers (`infos`) show the n commands
    missed before a recorded one; any of them may have been ON, so an ON state counts as
    commanded from n heartbeats (with margin) before that command until the watchdog
    plus slack after it.
    """
    on_commands = sorted(stamp_seconds(c.header.stamp) for c in commands if c.apply)
    unseen: list[tuple[float, float]] = []
    previous_seq, previous_stamp = 0, -math.inf
    for command, info in zip(commands, infos, strict=True):
        seq, stamp = info['publication_sequence_number'], stamp_seconds(command.header.stamp)
        missed = seq - 1 if seq <= previous_seq else seq - previous_seq - 1
        if missed > 0:
            start = stamp - missed * HEARTBEAT_MARGIN * HEARTBEAT_S
            unseen.append((start if seq <= previous_seq else max(start, previous_stamp),
                           stamp + WATCHDOG_S + SLACK_S))
        previous_seq, previous_stamp = seq, stamp
    late = []
    for state in states:
        t = stamp_seconds(state.header.stamp)
        if state.applicator_on and not any(a <= t <= b for a, b in unseen):
            i = bisect.bisect_right(on_commands, t)
            if i == 0 or t - on_commands[i - 1] > WATCHDOG_S + SLACK_S:
                late.append(t)
    return late


def statuses(arrays: Sequence[DiagnosticArray], prefix: str) -> list[DiagnosticStatus]:
    """Every status whose name starts with `prefix`, oldest first."""
    return [s for array in arrays for s in array.status if s.name.startswith(prefix)]


def is_fault(status: DiagnosticStatus) -> bool:
    return status.level in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR)


def wait_for_status(arrays: Callable[[], list[DiagnosticArray]], prefix: str, since: int,
                    matches: Callable[[DiagnosticStatus], bool], what: str,
                    timeout_s: float) -> DiagnosticStatus:
    """The first status of `prefix` in `arrays()[since:]` that `matches`; fails the test,
    naming `what` was awaited, after `timeout_s`."""
    def first() -> DiagnosticStatus | None:
        found = [s for s in statuses(arrays()[since:], prefix) if matches(s)]
        return found[0] if found else None

    wait_until(lambda: first() is not None, timeout_s)
    status = first()
    if status is None:
        seen = [(s.level, s.message) for s in statuses(arrays()[since:], prefix)][-5:]
        pytest.fail(f'{prefix}: no {what} within {timeout_s:g} s; the last ones: {seen}')
    return status


def wait_for_ok(arrays: Callable[[], list[DiagnosticArray]], prefix: str, since: int,
                timeout_s: float) -> DiagnosticStatus:
    """The first OK status of `prefix` in `arrays()[since:]`."""
    return wait_for_status(arrays, prefix, since, lambda s: s.level == DiagnosticStatus.OK,
                           'OK status', timeout_s)


def fault_saying(arrays: Callable[[], list[DiagnosticArray]], prefix: str, since: int,
                 words: str, timeout_s: float) -> DiagnosticStatus:
    """The first WARN/ERROR status of `prefix` in `arrays()[since:]` whose message has
    `words`."""
    return wait_for_status(arrays, prefix, since,
                           lambda s: is_fault(s) and words in s.message,
                           f'WARN/ERROR status saying {words!r}', timeout_s)


def arrived_since(drive: SimulatedDrive, topic: str, since_s: float,
                  good: Callable[[Any], bool] = lambda _: True) -> bool:
    """Whether a message on `topic` satisfying `good` arrived after `since_s` (monotonic)."""
    return any(t > since_s and good(msg) for t, msg in drive.timed_messages(topic))


def silent_nodes(drive: SimulatedDrive, within_s: float) -> list[str]:
    """Nodes of the graph without a /diagnostics report in the last `within_s` s."""
    newest: dict[str, float] = {}
    for t, array in drive.timed_messages(DIAGNOSTICS):
        for status in array.status:
            newest[status.name.split(':')[0]] = t
    now = time.monotonic()
    return [name for name in NAMES if now - newest.get(name, -math.inf) > within_s]


def assert_recovered(drive: SimulatedDrive, since: int, since_s: float) -> None:
    """After a fault ended (diagnostics index `since`, monotonic `since_s`): data flows,
    every node reports OK, none is silent or gone, and the relay stayed safe."""
    arrays = lambda: drive.messages(DIAGNOSTICS)  # noqa: E731
    for name in NAMES:
        assert drive.process(name).poll() is None, f'{name} exited: {drive.process(name).output()}'
    flows = {
        SAMPLES: lambda m: len(m.speed) > 0,
        ESTIMATE: lambda m: len(m.valid) > 0 and m.valid[-1],
        PAVEMENT: lambda m: math.isfinite(m.temperature),
    }
    for topic, good in flows.items():
        assert wait_until(lambda t=topic, g=good: arrived_since(drive, t, since_s, g),
                          RECOVERY_S), f'nothing good on {topic} since the fault ended'
    prefixes = [f'{name}:' for name in NAMES if name != 'controller_node']
    for prefix in (*prefixes, LAW, RELAY_FEEDBACK):
        wait_for_ok(arrays, prefix, since, RECOVERY_S)
    assert not silent_nodes(drive, within_s=2.5), silent_nodes(drive, within_s=2.5)
    late = relay_overruns(drive.messages(STATE), drive.messages(COMMAND),
                          drive.message_infos(COMMAND))
    assert not late, f'relay ON past the watchdog after the last ON command at {late[:5]}'


# --- a clock that jumps (use_sim_time): the controller and the relay alone ------------
class SimTime:
    """/clock published by the test at `rate` × real time; it can jump and stop."""

    PERIOD_S = 0.005

    def __init__(self, probe: TopicProbe, start_s: float = 1000.0, rate: float = 1.0) -> None:
        self._pub = probe.publisher('/clock', Clock, 10)
        self._now, self._rate = start_s, rate
        self._lock = threading.Lock()
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while self._running:
            with self._lock:
                self._now += self.PERIOD_S * self._rate
                now = self._now
            self._pub.publish(Clock(clock=stamp(now)))
            time.sleep(self.PERIOD_S)

    @property
    def rate(self) -> float:
        """s of ROS time per s of real time."""
        return self._rate

    def now(self) -> float:
        with self._lock:
            return self._now

    def jump(self, step_s: float) -> None:
        with self._lock:
            self._now += step_s

    def stop(self) -> None:
        """Stop publishing: the nodes' ROS time stands still."""
        self._running = False
        self._thread.join(timeout=5)


def stamp(seconds: float) -> Any:
    return Time(nanoseconds=round(seconds * 1e9)).to_msg()


class ColdIcyRoad:
    """What the sensors say on ice at 10 °F and 30 mph, stamped on the test's /clock, on a
    thread until `stop`: every `PERIOD_S` of ROS time (a fast clock's, within the
    controller's 0.5 s freshness), at most every `MIN_SLEEP_S` of real time."""

    PERIOD_S = 0.05
    MIN_SLEEP_S = 0.005

    def __init__(self, probe: TopicProbe, clock: SimTime) -> None:
        self._clock = clock
        self._pubs = {
            'estimate': probe.publisher(ESTIMATE, FrictionEstimate, ESTIMATE_QOS),
            'temperature': probe.publisher(PAVEMENT, Temperature, qos_profile_sensor_data),
            'samples': probe.publisher(SAMPLES, WheelSamples, qos_profile_sensor_data),
        }
        self._decisions = probe.publisher(DECISION, FrictionDecision, DECISION_QOS)
        assert probe.wait_for(lambda: all(p.get_subscription_count() > 0
                                          for p in (*self._pubs.values(), self._decisions)),
                              20)
        self._crossed = clock.now()
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while self._running:
            now = stamp(self._clock.now())
            self._decisions.publish(FrictionDecision(
                header=Header(stamp=now), change_stamp=stamp(self._crossed),
                decision=FrictionDecision.DECISION_LOW))
            estimate = FrictionEstimate(mu=[0.15] * 20, valid=[True] * 20, sample_rate=400.0)
            temperature = Temperature(temperature=fahrenheit_to_celsius(PAVEMENT_F))
            samples = WheelSamples(sample_rate=400.0, speed=[13.4] * 20)
            for name, msg in (('estimate', estimate), ('temperature', temperature),
                              ('samples', samples)):
                msg.header.stamp = now
                self._pubs[name].publish(msg)
            time.sleep(max(self.PERIOD_S / self._clock.rate, self.MIN_SLEEP_S))

    def stop(self) -> None:
        self._running = False
        self._thread.join(timeout=5)


@pytest.fixture
def on_sim_time() -> Iterator[tuple[TopicProbe, dict[str, NodeProcess]]]:
    """controller_node and relay_node with use_sim_time, and a probe recording them."""
    with TopicProbe('sim_time_probe') as probe:
        probe.record(STATE, ApplicatorState, STATE_QOS)
        probe.record(COMMAND, ApplicationCommand, COMMAND_QOS)
        probe.record(DIAGNOSTICS, DiagnosticArray, 50)
        sim_time = ('--ros-args', '-p', 'use_sim_time:=true')
        procs = {'relay_node': start('applicator_control', 'relay_node', *sim_time,
                                     '-p', f'watchdog_s:={WATCHDOG_S}'),
                 'controller_node': start('applicator_control', 'controller_node', *sim_time)}
        try:
            yield probe, procs
        finally:
            for proc in procs.values():
                interrupt(proc, timeout=STOP_S)


def applicator_on(probe: TopicProbe) -> bool:
    states = probe.messages(STATE)
    return bool(states) and states[-1].applicator_on


def assert_stops_cleanly(procs: dict[str, NodeProcess]) -> None:
    """SIGINT to each: exit 0 within STOP_S, no traceback."""
    for name, proc in procs.items():
        started = time.monotonic()
        code, output = interrupt(proc, timeout=STOP_S)
        took = time.monotonic() - started
        assert code == 0 and took < STOP_S, f'{name}: exit {code} after {took:.1f} s\n{output}'
        assert 'Traceback' not in output, f'{name}:\n{output}'


def test_a_clock_jump_stops_the_applicator_and_control_resumes(on_sim_time):
    """/clock jumps 30 s forward, then 60 s back, then stops. Either way the controller
    stops the applicator at once, warns, and applies again on the new time line. Stopped:
    no heartbeat, so the relay turns it OFF (lease and wall-time watchdog); both nodes
    still stop on SIGINT (the relay's timer must not wait for the clock)."""
    probe, procs = on_sim_time
    arrays = lambda: probe.messages(DIAGNOSTICS)  # noqa: E731
    clock = SimTime(probe)
    road = ColdIcyRoad(probe, clock)
    try:
        assert probe.wait_for(lambda: applicator_on(probe), 30), 'never applied on ice'
        since = len(arrays())
        clock.jump(30.0)
        fault_saying(arrays, LAW, since, 'clock went forward', 5)
        wait_for_ok(arrays, LAW, len(arrays()), 10)
        assert probe.wait_for(lambda: applicator_on(probe), 5)

        since, jumped = len(arrays()), time.monotonic()
        clock.jump(-60.0)
        assert probe.wait_for(lambda: any(t > jumped and not s.applicator_on
                                          for t, s in probe.timed_messages(STATE)), 1.0), \
            'the applicator was not stopped when the clock went back'
        fault_saying(arrays, LAW, since, 'clock went back', 5)
        assert probe.wait_for(lambda: applicator_on(probe), 10), 'control did not resume'
        wait_for_ok(arrays, LAW, len(arrays()), 10)
    finally:
        road.stop()
        clock.stop()
    assert probe.wait_for(lambda: not applicator_on(probe), WATCHDOG_S + SLACK_S + 0.5), \
        'with the clock stopped the relay stayed ON'
    assert probe.messages(STATE)[-1].fault.startswith('watchdog')
    # Stamps are on the jumping clock here, so the relay's own account is checked: ON only
    # while commanded ON, by a command at most the watchdog old (wall time).
    overruns = [s for s in probe.messages(STATE) if s.applicator_on and not (
        s.commanded_on and 0.0 <= s.last_command_age <= WATCHDOG_S + SLACK_S)]
    assert not overruns, overruns[:3]
    assert_stops_cleanly(procs)
    assert not applicator_on(probe)


def test_the_controller_and_relay_stop_cleanly_while_the_clock_runs_fast(on_sim_time):
    """/clock at 20× real time with the applicator on: SIGINT stops both promptly, no
    traceback (a callback may be running when rclpy shuts the context down)."""
    probe, procs = on_sim_time
    clock = SimTime(probe, rate=20.0)
    road = ColdIcyRoad(probe, clock)
    try:
        assert probe.wait_for(lambda: applicator_on(probe), 30), 'never applied on ice'
        time.sleep(1.0)
        assert_stops_cleanly(procs)
    finally:
        road.stop()
        clock.stop()


def test_a_truck_stopping_on_ice_stops_the_spreader_at_once(tmp_path):
    """The truck brakes to a standstill in the middle of an ice patch and stands there for
    15 s: below validity.min_speed_mps (2 m/s) the estimate is invalid, a fault, so the
    spreader goes OFF at once instead of waiting for the spreader to reach a road
    position it never reaches. Its own short drive, beside the shared graph's."""
    lead_in_s, speed_mph = 4.0, 30.0
    scenario = {
        'name': 'stop_on_ice', 'seed': 8, 'speed_unit': 'mph',
        'speed': {'points': [[0.0, speed_mph], [14.0, speed_mph], [17.0, 0.0], [32.0, 0.0]]},
        'duration_s': 32.0, 'roughness': 'average',
        'surfaces': [{'surface': 'dry_asphalt', 'length_m': 60.0 + lead_in_s * 13.4},
                     {'surface': 'ice', 'length_m': 560.0, 'transition_m': 2.0}],
    }
    path = tmp_path / 'stop_on_ice.yaml'
    path.write_text(yaml.safe_dump(scenario, sort_keys=False), encoding='utf-8')
    with SimulatedDrive(path, PAVEMENT_F, tmp_path) as drive:
        assert drive.start_daq()
        assert wait_until(lambda: any(s.applicator_on for s in drive.messages(STATE)), 30), \
            'never applied on the ice'
        assert wait_until(drive.daq_ended, 40)
        samples = drive.messages(SAMPLES)
    slow = [stamp_seconds(b.header.stamp) + i / b.sample_rate for b in samples
            for i, v in enumerate(b.speed) if v < 2.0]
    assert slow, 'the truck never stopped'
    stopped = slow[0]
    MATRIX.append(MatrixRow('truck stopping on ice (from below 2 m/s)',
                            on_after(drive, stopped), 0.0))
    assert MATRIX[-1].beyond_law_s <= SLACK_S, MATRIX[-1]
    late_on = [stamp_seconds(s.header.stamp) - stopped for s in drive.messages(STATE)
               if s.applicator_on and stamp_seconds(s.header.stamp) > stopped + SLACK_S]
    assert not late_on, f'spreading while standing: {late_on[:3]}'


# --- the shared graph -----------------------------------------------------------------
@pytest.fixture(scope='module')
def graph(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SimulatedDrive]:
    """The whole graph on the dry/ice drive, the applicator switched on at least once."""
    workdir = tmp_path_factory.mktemp('fault_graph')
    scenario = write_scenario(workdir / 'dry_ice_patches.yaml', SPEED_MPH, ROAD, seed=5)
    with SimulatedDrive(scenario, PAVEMENT_F, workdir, parameters=PARAMETERS,
                        roadwatch_rate_hz=10.0) as drive:
        assert drive.start_daq(), 'the graph did not match'
        assert wait_until(lambda: any(s.applicator_on for s in drive.messages(STATE)), 60), \
            'the applicator never switched on over the ice'
        yield drive


@pytest.fixture(scope='module')
def faulty_csv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """12 s of the dry/ice drive as a DAQ CSV: NaN force at 4–4.5 s, saturated at 6–6.5 s."""
    workdir = tmp_path_factory.mktemp('faulty_csv')
    scenario = write_scenario(workdir / 'short.yaml', SPEED_MPH, ROAD[:2], seed=6,
                              lead_in_s=0.0)
    clean, faulty = workdir / 'clean.csv', workdir / 'faulty.csv'
    assert export_scenario(['--scenario', str(scenario), '--duration', '12',
                            '--output-csv', str(clean)]) == 0
    with clean.open(newline='') as source, faulty.open('w', newline='') as target:
        reader, writer = csv.DictReader(source), None
        for row in reader:
            if writer is None:
                writer = csv.DictWriter(target, reader.fieldnames)
                writer.writeheader()
            t = float(row['time_s'])
            if 4.0 <= t < 4.5:
                row['lateral_force_n'] = 'nan'
            elif 6.0 <= t < 6.5:
                row['lateral_force_n'] = '5000'  # beyond the 1000 lbf load cell's range
            writer.writerow(row)
    return faulty


@dataclass(frozen=True)
class NodeFault:
    """How a stopped or killed node shows: the status that reports it, and its words."""

    reported_by: str
    words: str
    hold_s: float
    """s the node stays stopped or dead: long enough for the fault to be noticed."""


NODE_FAULTS = {
    'controller_node': NodeFault('relay_node:', 'no command', 2.0),
    'relay_node': NodeFault(RELAY_FEEDBACK, 'no state from the relay', 2.0),
    'filter_node': NodeFault('change_detector_node:', 'no input for', 2.0),
    'change_detector_node': NodeFault(LAW, 'friction decision', 2.0),
    'daq_node': NodeFault('steering_compensation_node:', 'no input for', 2.0),
    'steering_compensation_node': NodeFault('filter_node:', 'no input for', 2.0),
    'roadwatch_node': NodeFault(LAW, 'pavement temperature', TEMPERATURE_AGE_S + 1.5),
}
"""A stopped daq_node is the DAQ stream pausing for 2 s."""

INPUT_AGE_S = {
    'controller_node': LEASE_S, 'relay_node': 0.0, 'filter_node': LEASE_S,
    'change_detector_node': LEASE_S, 'daq_node': LEASE_S,
    'steering_compensation_node': LEASE_S, 'roadwatch_node': TEMPERATURE_AGE_S,
}
"""How long the law itself may keep spreading after the node stops: the age up to which
the input it provides still counts (a stopped controller: the lease it last gave)."""


@dataclass
class MatrixRow:
    """One case of the fault matrix: how long the relay stayed ON after the fault."""

    case: str
    on_after_s: float
    """s from the fault to the relay's OFF, by the relay's stamps (0: it was OFF)."""
    allowed_s: float
    """s the law itself allows (INPUT_AGE_S)."""

    @property
    def beyond_law_s(self) -> float:
        return max(0.0, self.on_after_s - self.allowed_s)


MATRIX: list[MatrixRow] = []
"""Filled by the cases, printed at the end of the module (`fault_matrix`)."""


@pytest.fixture(scope='module', autouse=True)
def fault_matrix(request: pytest.FixtureRequest) -> Iterator[None]:
    """Prints the worst time ON beyond the law of every case once the module is done."""
    yield
    reporter = request.config.pluginmanager.get_plugin('terminalreporter')
    lines = ['', 'fault matrix: relay ON after the fault, by its stamps',
             f'{"case":<46} {"ON after [s]":>12} {"law [s]":>8} {"beyond [s]":>10}']
    lines += [f'{r.case:<46} {r.on_after_s:12.3f} {r.allowed_s:8.3f} {r.beyond_law_s:10.3f}'
              for r in MATRIX]
    if MATRIX:
        worst = max(MATRIX, key=lambda r: r.beyond_law_s)
        lines.append(f'worst beyond the law: {worst.beyond_law_s:.3f} s ({worst.case}); '
                     f'bound: the watchdog, {WATCHDOG_S} s')
    for line in lines:
        if reporter is not None:
            reporter.write_line(line)


def wait_until_spreading(drive: SimulatedDrive) -> None:
    """Wait for the relay to be ON over an ice stretch (at most one dry/ice cycle)."""
    assert wait_until(lambda: drive.messages(STATE)[-1].applicator_on, 40), \
        'the relay never switched on over the ice'


def on_after(drive: SimulatedDrive, fault_s: float) -> float:
    """s the relay stayed ON after `fault_s` (time.time()), by the stamps of its states:
    to the first OFF state after it; 0 if it was OFF then."""
    states = [(stamp_seconds(s.header.stamp), s) for s in drive.messages(STATE)]
    before = [s for t, s in states if t <= fault_s]
    if before and not before[-1].applicator_on:
        return 0.0
    off = [t for t, s in states if t > fault_s and not s.applicator_on]
    assert off, 'the relay never switched OFF after the fault'
    return off[0] - fault_s


def record_row(drive: SimulatedDrive, case: str, fault_s: float, allowed_s: float) -> None:
    """Measure one case into MATRIX and bound it: never ON beyond the law for longer than
    one relay state period and the transport (SLACK_S)."""
    row = MatrixRow(case, on_after(drive, fault_s), allowed_s)
    MATRIX.append(row)
    assert row.beyond_law_s <= SLACK_S, row


def inject_and_recover(drive: SimulatedDrive, fault: Callable[[], None],
                       repair: Callable[[], None], hold_s: float, reported_by: str,
                       words: str) -> DiagnosticStatus:
    """Run `fault`, wait `hold_s`, `repair`; a WARN/ERROR status of `reported_by` saying
    `words` must have appeared, and then everything must recover. Returns that status."""
    arrays = lambda: drive.messages(DIAGNOSTICS)  # noqa: E731
    since = len(arrays())
    fault()
    time.sleep(hold_s)
    status = fault_saying(arrays, reported_by, since, words, FAULT_TIMEOUT_S)
    repaired = len(arrays()), time.monotonic()
    repair()
    assert_recovered(drive, *repaired)
    return status


def test_the_graph_applies_on_ice_and_every_node_reports_ok(graph):
    """Before any fault: the loop works (relay ON over ice, OFF on dry road) and every
    node's status is OK, so the checks below can tell a fault from the normal state."""
    assert wait_until(lambda: any(not s.applicator_on for s in graph.messages(STATE)[-5:]),
                      30), 'the relay never switched off on dry road'
    assert_recovered(graph, 0, 0.0)


@pytest.mark.parametrize('name', list(NODE_FAULTS))
def test_a_killed_node_is_reported_and_the_graph_recovers_once_it_is_restarted(graph, name):
    """SIGKILL while spreading: no cleanup at all. The relay goes OFF once the killed
    node's input has aged out (a dead controller: its lease; a dead relay process leaves
    its output to the external watchdog, test_relay_process_faults), downstream nodes
    report the silence, and a restarted node rejoins the graph without acting on what
    its predecessor decided (a restarted daq_node starts a new stream: the decision is
    unknown until it has settled)."""
    node = NODE_FAULTS[name]
    wait_until_spreading(graph)
    fault_s = time.time()

    def restart() -> None:
        restarted = time.time()
        graph.restart(name)
        if name == 'daq_node':  # a new stream on dry road: nothing may be spread on it
            settled = wait_until(lambda: any(
                stamp_seconds(d.header.stamp) > restarted
                and d.decision != FrictionDecision.DECISION_UNKNOWN
                for d in graph.messages(DECISION)), 20)
            assert settled, 'the detector never decided on the new stream'
            spread = [stamp_seconds(s.header.stamp) - restarted
                      for s in graph.messages(STATE) if s.applicator_on
                      and restarted < stamp_seconds(s.header.stamp) < time.time()]
            assert not spread, f'spread on the new stream before it was decided: {spread[:3]}'

    inject_and_recover(graph, lambda: graph.process(name).send_signal(signal.SIGKILL),
                       restart, node.hold_s, node.reported_by, node.words)
    if name != 'relay_node':  # its states stop with it
        record_row(graph, f'SIGKILL {name}', fault_s, INPUT_AGE_S[name])


@pytest.mark.parametrize('name', list(NODE_FAULTS))
def test_a_stopped_node_is_reported_and_the_graph_recovers_once_it_continues(graph, name):
    """SIGSTOP then SIGCONT while spreading: a node frozen mid-callback (held sockets,
    queued messages) must resume on its own; a stopped daq_node is a 2 s pause of the
    sample stream. A resumed controller never re-sends its old ON."""
    node = NODE_FAULTS[name]
    proc = graph.process(name)
    wait_until_spreading(graph)
    fault_s = time.time()
    inject_and_recover(graph, lambda: proc.send_signal(signal.SIGSTOP),
                       lambda: proc.send_signal(signal.SIGCONT), node.hold_s, node.reported_by,
                       node.words)
    if name != 'relay_node':
        record_row(graph, f'SIGSTOP {name}', fault_s, INPUT_AGE_S[name])


def test_a_detector_parameter_change_during_a_spot_stops_until_it_has_decided_again(graph):
    """A valid re-tuning of the change detector while spreading: its decision is unknown
    until it has settled on the stream again, so the spreader goes OFF at once."""
    wait_until_spreading(graph)
    fault_s = time.time()
    # not the §3.2 rule: the controller would warn of a detector deciding by another one
    value = Parameter('weighted_threshold', value=10.5).to_parameter_msg()
    result = graph.call(SetParameters, '/change_detector_node/set_parameters',
                        SetParameters.Request(parameters=[value])).results[0]
    assert result.successful, result.reason
    def restarted() -> list[float]:
        return [stamp_seconds(d.header.stamp) for d in graph.messages(DECISION)
                if stamp_seconds(d.header.stamp) >= fault_s and d.reason == 'parameters changed']

    assert wait_until(restarted, 5), 'the decision did not restart'
    assert wait_until(lambda: any(stamp_seconds(s.header.stamp) > fault_s and not s.applicator_on
                                  for s in graph.messages(STATE)), 5), 'still spreading'
    record_row(graph, 'change_detector_node parameter change (from its unknown decision)',
               restarted()[0], 0.0)
    assert_recovered(graph, len(graph.messages(DIAGNOSTICS)), time.monotonic())


def test_a_vanished_roadwatch_port_is_reported_and_the_driver_reconnects(graph):
    """The USB adapter unplugged for 2 s: roadwatch_node reports the lost port (ERROR),
    publishes no stale reading as current, and reads the sensor again once it is back."""
    def reconnects() -> int:
        status = statuses(graph.messages(DIAGNOSTICS), 'roadwatch_node:')[-1]
        return int({kv.key: kv.value for kv in status.values}['reconnects'])

    before = reconnects()
    status = inject_and_recover(graph, graph.simulator.vanish, graph.simulator.reappear, 2.0,
                                'roadwatch_node:', 'serial port')
    assert status.level == DiagnosticStatus.ERROR
    assert reconnects() == before + 1


def test_a_burst_of_corrupt_frames_is_rejected_and_reported(graph):
    """10 % corrupt RoadWatch frames until at least three were corrupted: none of them is
    published (every reading is the sensor's temperature), roadwatch_node warns while
    frames are rejected and is OK again once they stop."""
    sim = graph.simulator
    corrupted = sim.counters.frames_corrupted
    started = time.monotonic()

    def burst() -> None:
        sim.corrupt_ratio = 0.1
        assert wait_until(lambda: sim.counters.frames_corrupted >= corrupted + 3, 20)
        sim.corrupt_ratio = 0.0

    inject_and_recover(graph, burst, lambda: None, 0.0, 'roadwatch_node:', 'rejected')
    sent = fahrenheit_to_celsius(PAVEMENT_F)
    readings = {m.temperature for t, m in graph.timed_messages(PAVEMENT) if t > started}
    assert {r for r in readings if not math.isnan(r)} == {sent}, readings


def test_nan_and_saturated_samples_are_reported_and_estimation_resumes(graph, faulty_csv):
    """daq_node replays a recording with 0.5 s of NaN force and 0.5 s of force beyond the
    load cell's range: it flags and reports them (WARN), the friction nodes count them as
    unusable, and all is OK again after them and the recording's end."""
    arrays = lambda: graph.messages(DIAGNOSTICS)  # noqa: E731
    since = len(arrays())
    code, output = interrupt(graph.process('daq_node'), timeout=STOP_S)
    assert code == 0 and 'Traceback' not in output, output
    graph.restart('daq_node', 'source:=csv', f'csv.path:={faulty_csv}')
    reported = {}
    for words in ('non finite samples', 'saturated samples'):
        def said(w: str = words) -> bool:
            found = [s for s in statuses(arrays()[since:], 'daq_node:') if w in s.message]
            reported.update({w: found[0]} if found else {})
            return bool(found)
        assert wait_until(said, 20), f'daq_node never reported {words}'
        assert reported[words].level == DiagnosticStatus.WARN
    assert wait_until(lambda: any(
        is_fault(s) and 'unusable' in s.message
        for s in statuses(arrays()[since:], 'steering_compensation_node:')), 5)
    assert wait_until(lambda: statuses(arrays(), 'daq_node:')[-1].message
                      == 'end of recorded data', 20)
    code, output = interrupt(graph.process('daq_node'), timeout=STOP_S)
    assert code == 0 and 'Traceback' not in output, output
    repaired = len(arrays()), time.monotonic()
    graph.restart('daq_node')
    assert_recovered(graph, *repaired)


def test_every_node_stops_on_sigint_promptly_and_without_a_traceback(graph):
    """After all the faults: nothing is deadlocked. Each node stops on SIGINT within STOP_S
    with exit code 0 and no traceback; the relay, stopped last, ends OFF."""
    for name in [GRAPH[-1][1], *NAMES[:-1]]:  # the source first, the relay last
        started = time.monotonic()
        code, output = interrupt(graph.process(name), timeout=STOP_S)
        took = time.monotonic() - started
        assert code == 0 and took < STOP_S, f'{name}: exit {code} after {took:.1f} s\n{output}'
        assert 'Traceback' not in output, f'{name}:\n{output}'
    assert wait_until(lambda: not graph.messages(STATE)[-1].applicator_on, 2)

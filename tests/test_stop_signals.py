"""Every node stops cleanly on two stop signals 0.02-0.5 s apart, whenever they come.

What a terminal Ctrl-C under `ros2 launch` delivers: the terminal's SIGINT and launch's
own, close together. Each installed executable is started in a namespace of its own and
signalled while it is still importing (as soon as its entry point caught the signals,
and 0.25 s later) and once it runs (the relay commanded ON first); it must exit 0 without
a traceback, and the relay's last state must be OFF.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
import signal
import threading
import time

from rclpy.duration import Duration

from applicator_control.qos import COMMAND_QOS, STATE_QOS
from friction_msgs.msg import ApplicationCommand, ApplicatorState

from node_processes import catches, finish, start, wait_until
from snowplow_graph import GRAPH
from topic_probe import TopicProbe

NODES = [*GRAPH, ('piezo_analysis', 'slip_angle_node')]
SIGINT, SIGTERM = signal.SIGINT, signal.SIGTERM


@dataclass(frozen=True)
class Case:
    """Signals `first`, then `second` `gap_s` later; `at` is when the first is sent."""

    at: str            # 'importing' (+ `delay_s`) or 'running'
    first: int
    second: int
    gap_s: float
    delay_s: float = 0.0


CASES = [
    Case('importing', SIGINT, SIGINT, 0.05),
    Case('importing', SIGINT, SIGTERM, 0.3, delay_s=0.25),
    Case('running', SIGINT, SIGINT, 0.02),
    Case('running', SIGTERM, SIGINT, 0.5),
]


@dataclass
class Run:
    package: str
    name: str
    case: Case
    namespace: str
    code: int | None = None
    output: str = ''
    problem: str = ''
    second_sent: bool = False


def test_every_node_stops_cleanly_on_two_signals_at_any_time():
    runs = [Run(package, name, case, f'/stop_{index}_{case_index}')
            for index, (package, name) in enumerate(NODES)
            for case_index, case in enumerate(CASES)]
    with TopicProbe('stop_signal_probe') as probe:
        relays = {run.namespace: (
            probe.publisher(f'{run.namespace}/applicator/command', ApplicationCommand,
                            COMMAND_QOS),
            f'{run.namespace}/applicator/state')
            for run in runs if run.name == 'relay_node'}
        for _, topic in relays.values():
            probe.record(topic, ApplicatorState, STATE_QOS)
        graph_lock = threading.Lock()

        def joined(run: Run) -> bool:
            with graph_lock:
                return (run.name, run.namespace) in probe.node.get_node_names_and_namespaces()

        def relay_on(run: Run) -> bool:
            commands, topic = relays[run.namespace]
            command = ApplicationCommand(apply=True)  # like the heartbeat: leased
            now = probe.node.get_clock().now()
            command.header.stamp = now.to_msg()
            command.valid_until = (now + Duration(seconds=0.5)).to_msg()
            commands.publish(command)
            states = probe.messages(topic)
            return bool(states) and states[-1].applicator_on

        def signal_twice(run: Run) -> None:
            proc = start(run.package, run.name, '--ros-args', '-r', f'__ns:={run.namespace}')
            case = run.case
            try:
                ready = wait_until(lambda: catches(proc, SIGTERM), 30, interval=0.001)
                if ready and case.at == 'running':
                    ready = wait_until(lambda: joined(run), 60) and (
                        run.name != 'relay_node' or wait_until(lambda: relay_on(run), 10))
                if not ready:
                    run.problem = f'never got {case.at}'
                time.sleep(case.delay_s)
                proc.send_signal(case.first)
                time.sleep(case.gap_s)
                if proc.poll() is None:
                    proc.send_signal(case.second)
                    run.second_sent = True
            finally:
                run.code, run.output = finish(proc, timeout=30)

        with ThreadPoolExecutor(max_workers=4) as pool:
            list(pool.map(signal_twice, runs))
        for run in runs:
            if run.name == 'relay_node':
                topic = relays[run.namespace][1]
                if not wait_until(lambda t=topic: not (s := probe.messages(t)) or not
                                  s[-1].applicator_on, 2):
                    run.problem += ' relay ended ON'
    failed = [f'{r.name} {r.case}: exit {r.code} {r.problem}\n{r.output[-2000:]}'
              for r in runs if r.code != 0 or 'Traceback' in r.output or r.problem]
    assert not failed, '\n'.join(failed)
    # a node quick to stop may exit before a second signal 0.3 s or more later; the short
    # gaps reach nodes still stopping, while importing and while running
    assert all(any(r.second_sent for r in runs if r.case.at == at)
               for at in ('importing', 'running'))

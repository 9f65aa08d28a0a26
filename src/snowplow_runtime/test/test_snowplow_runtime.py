"""snowplow_runtime: the nodes' shared main() and /diagnostics reporter."""

from __future__ import annotations

import signal

from diagnostic_msgs.msg import DiagnosticArray
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from snowplow_runtime.diagnostics import DIAGNOSTICS_TOPIC, OK, WARN, DiagnosticsPublisher
from snowplow_runtime.node_main import CONFIG_EXIT_CODE, run_node, spin_until_signal
from snowplow_runtime.stop_signals import STOP_SIGNALS, run_entry_point, stop_requested


class SettingError(Exception):
    pass


class Recorder:
    def __init__(self) -> None:
        self.calls: list[str] = []

    def node(self) -> Node:
        node = Node('runtime_test_node')
        original = node.destroy_node

        def destroy() -> None:
            self.calls.append('destroy')
            original()

        node.destroy_node = destroy
        return node

    def cleanup(self, node: Node) -> None:
        self.calls.append('cleanup')


def interrupted(node: Node) -> None:
    raise KeyboardInterrupt


def test_ctrl_c_cleans_up_then_destroys_and_shuts_down():
    recorder = Recorder()
    run_node(recorder.node, 'runtime_test_node', (SettingError,), [],
             spin=interrupted, cleanup=recorder.cleanup)
    assert recorder.calls == ['cleanup', 'destroy']
    assert not rclpy.ok()


def test_a_bad_setting_is_one_fatal_line_and_an_exit_code(capfd: pytest.CaptureFixture):
    def bad_setting() -> Node:
        raise SettingError('window_s must be > 0, got -1.0')

    with pytest.raises(SystemExit) as exit_info:
        run_node(bad_setting, 'runtime_test_node', (SettingError,), [])
    assert exit_info.value.code == CONFIG_EXIT_CODE != 0
    err = capfd.readouterr().err
    assert 'window_s must be > 0, got -1.0' in err and 'Traceback' not in err
    assert not rclpy.ok()


def test_other_errors_are_not_swallowed():
    def broken(node: Node) -> None:
        raise RuntimeError('a bug')

    recorder = Recorder()
    with pytest.raises(RuntimeError, match='a bug'):
        run_node(recorder.node, 'runtime_test_node', (SettingError,), [], spin=broken)
    assert recorder.calls == ['destroy']
    assert not rclpy.ok()


def test_statuses_are_named_after_the_node_and_published_stamped():
    rclpy.init()
    try:
        node = Node('reporting_node')
        received: list[DiagnosticArray] = []
        node.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, received.append, 10)
        diagnostics = DiagnosticsPublisher(node)
        daq = diagnostics.status('friction wheel DAQ', WARN, 'dropped samples', 'sim',
                                 {'dropped': 3, 'rate': 400.0})
        relay = diagnostics.status('relay feedback', OK, 'relay off', 'applicator', {})
        diagnostics.publish(daq, relay)
        for _ in range(50):
            rclpy.spin_once(node, timeout_sec=0.1)
            if received:
                break
        assert len(received) == 1
        first, second = received[0].status
        assert first.name == 'reporting_node: friction wheel DAQ'
        assert first.level == WARN and first.message == 'dropped samples'
        assert first.hardware_id == 'sim'
        assert [(kv.key, kv.value) for kv in first.values] == [('dropped', '3'), ('rate', '400.0')]
        assert second.name == 'reporting_node: relay feedback' and second.level == OK
        assert received[0].header.stamp.sec > 0
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_an_error_after_the_context_shut_down_is_the_stop():
    def cut_short(node: Node) -> None:
        rclpy.shutdown()
        raise RuntimeError('publisher\'s context is invalid')

    recorder = Recorder()
    run_node(recorder.node, 'runtime_test_node', (SettingError,), [], spin=cut_short)
    assert recorder.calls == ['destroy']


@pytest.fixture
def signal_handlers():
    """Restores this process's SIGINT and SIGTERM handlers and clears the stop request."""
    previous = {signum: signal.getsignal(signum) for signum in STOP_SIGNALS}
    yield
    for signum, handler in previous.items():
        signal.signal(signum, handler)
    stop_requested.clear()


@pytest.mark.parametrize('executor', [SingleThreadedExecutor, EventsExecutor])
def test_spin_until_signal_ends_on_sigint_with_the_context_still_up(signal_handlers, executor):
    made: list[object] = []
    spin = spin_until_signal(executor=lambda: made.append(executor()) or made[-1])

    def make() -> Node:
        node = Node('runtime_test_node')
        node.create_timer(0.2, lambda: signal.raise_signal(signal.SIGINT))
        return node

    context_up: list[bool] = []
    run_node(make, 'runtime_test_node', (SettingError,), [], spin=spin,
             cleanup=lambda node: context_up.append(rclpy.ok()))
    assert context_up == [True]
    assert len(made) == 1
    assert not rclpy.ok()


def write_module(directory, name: str, body: str) -> str:
    (directory / f'{name}.py').write_text(body)
    return name


def test_a_stop_signal_while_the_node_module_imports_ends_it_before_main(
        tmp_path, monkeypatch, signal_handlers):
    monkeypatch.syspath_prepend(str(tmp_path))
    module = write_module(tmp_path, 'importing_node', (
        'import signal\n'
        'signal.raise_signal(signal.SIGINT)\n'
        'signal.raise_signal(signal.SIGTERM)\n'
        'def main():\n'
        '    raise AssertionError("main() ran after a stop was requested")\n'))
    run_entry_point(module)
    assert stop_requested.is_set()
    assert all(signal.getsignal(signum) == signal.SIG_IGN for signum in STOP_SIGNALS)


def test_signals_during_main_only_request_the_stop(tmp_path, monkeypatch, signal_handlers):
    monkeypatch.syspath_prepend(str(tmp_path))
    module = write_module(tmp_path, 'running_node', (
        'import signal\n'
        'from snowplow_runtime.stop_signals import stop_requested\n'
        'calls = []\n'
        'def main():\n'
        '    for _ in range(3):\n'
        '        signal.raise_signal(signal.SIGINT)\n'
        '    signal.raise_signal(signal.SIGTERM)\n'
        '    calls.append(stop_requested.is_set())\n'))
    run_entry_point(module)
    import running_node
    assert running_node.calls == [True]


def test_run_node_does_not_start_once_a_stop_was_requested(signal_handlers):
    stop_requested.set()
    recorder = Recorder()
    run_node(recorder.node, 'runtime_test_node', (SettingError,), [])
    assert recorder.calls == []
    assert not rclpy.ok()


def test_a_detector_rule_other_than_the_controllers_is_named():
    from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW, rule_mismatch

    ours = (MU_ON_BELOW, MU_OFF_AT)
    assert rule_mismatch(ours, ours) == ''
    assert rule_mismatch((0.0, 0.0), ours) == ''  # not stated
    assert rule_mismatch((0.55, 0.65), ours) == (
        'the change detector decides low below 0.55 and clears at 0.65; this controller is '
        'set to 0.6 and 0.65')
    assert rule_mismatch((0.6, 0.7), ours)

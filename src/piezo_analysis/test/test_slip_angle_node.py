"""slip_angle_node in-process: live PiezoVoltage batches and bag input give analyze_trace."""

from collections.abc import Callable, Iterator
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
import yaml

from friction_msgs.msg import PiezoVoltage, SlipAngleEstimate
from piezo_analysis.errors import ConfigurationError
from piezo_analysis.friction_estimation import SlipMap
from piezo_analysis.patch_analysis import (
    AnalysisParams,
    PatchResult,
    SignalParams,
    analyze_trace,
    fit_reference_profile,
)
from piezo_analysis.slip_angle_node import (
    PARAMETERS,
    SlipAngleNode,
    main,
    to_slip_angle_estimate,
)
from piezo_analysis.synthetic_trace import PatchSpec, TraceTiming, synthetic_trace
from piezo_analysis.tire_models import beam_deflection
from piezo_analysis.trace_bag import read_trace_bag, write_trace_bag
from piezo_analysis.trace_csv import read_trace_csv, write_trace_csv
from piezo_analysis.voltage_stream import VoltageBatch, split_into_batches
from snowplow_runtime.node_main import CONFIG_EXIT_CODE

PACKAGE = Path(__file__).resolve().parents[1]
FZ_N = 160.0
BK = 200000.0
RATE_HZ = 1000.0
FIELDS = ('slip_angle', 'alpha', 'beta', 'contact_patch_length', 'sliding_start', 'mu',
          'whole_patch_sliding', 'fit_residual', 'status', 'message')


def run(slip_deg: float, rng: np.random.Generator, revolutions: int = 4):
    lateral = None
    if slip_deg:
        def lateral(x):
            return beam_deflection(x, 0.09, np.radians(slip_deg), 0.07)
    return synthetic_trace(PatchSpec(0.09, 174.75, lateral), TraceTiming(revolutions=revolutions),
                           noise_v=0.002, bias_v=0.01, rng=rng)


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    folder = tmp_path_factory.mktemp('node')
    rng = np.random.default_rng(11)
    reference = folder / 'zero.csv'
    zero = run(0.0, rng)
    write_trace_csv(reference, zero.time_s, zero.voltage_v)
    four = run(4.0, rng)
    bag = folder / 'four'
    write_trace_bag(bag, four.time_s, four.voltage_v, RATE_HZ)
    zero_slip = fit_reference_profile(*read_trace_csv(reference), SignalParams())
    params = AnalysisParams(zero_slip=zero_slip, fz_n=FZ_N, slip_map=SlipMap(0.15, 3.5),
                            bk_n_per_m2=BK)
    return {'reference': reference, 'bag': bag, 'trace': four, 'params': params}


def overrides(data, **extra) -> list[Parameter]:
    values = {'reference_csv': str(data['reference']), 'fz_n': FZ_N, 'slip_a': 0.15,
              'slip_b': 3.5, 'bk_n_per_m2': BK, 'diagnostics_period_s': 0.1, **extra}
    return [Parameter(name, value=value) for name, value in values.items()]


@pytest.fixture
def ros() -> Iterator[tuple[Context, SingleThreadedExecutor]]:
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    yield context, executor
    executor.shutdown()
    rclpy.try_shutdown(context=context)


class Listener:
    """A probe node recording estimates and diagnostics."""

    def __init__(self, context: Context, executor: SingleThreadedExecutor) -> None:
        self.node = rclpy.create_node('slip_angle_probe', context=context)
        self.executor = executor
        self.estimates: list[SlipAngleEstimate] = []
        self.diagnostics: list[DiagnosticArray] = []
        self.results_sub = self.node.create_subscription(
            SlipAngleEstimate, 'piezo/slip_angle', self.estimates.append,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append,
                                      10)
        self.voltage_pub = self.node.create_publisher(PiezoVoltage, 'piezo/voltage',
                                                      qos_profile_sensor_data)
        executor.add_node(self.node)

    def spin_until(self, done: Callable[[], bool], timeout: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout
        while not done():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def diagnostic_values(self) -> dict[str, str]:
        return {kv.key: kv.value for kv in self.diagnostics[-1].status[0].values}


def start(data, context, executor, **extra) -> tuple[SlipAngleNode, Listener]:
    listener = Listener(context, executor)
    node = SlipAngleNode(context=context, parameter_overrides=overrides(data, **extra))
    executor.add_node(node)
    return node, listener


def message(batch: VoltageBatch) -> PiezoVoltage:
    msg = PiezoVoltage(first_sequence=batch.first_sequence, sample_rate=batch.sample_rate_hz,
                       voltage=batch.voltage_v.tolist())
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(batch.stamp_ns, 1_000_000_000)
    return msg


def publish(node: SlipAngleNode, listener: Listener, batches: list[VoltageBatch]) -> None:
    """Publish batch by batch, each once the node has taken the previous one."""
    assert listener.spin_until(lambda: listener.voltage_pub.get_subscription_count() > 0
                               and listener.results_sub.get_publisher_count() > 0)
    for batch in batches:
        received = node.stream.samples
        listener.voltage_pub.publish(message(batch))
        assert listener.spin_until(lambda: node.stream.samples > received)  # noqa: B023


def assert_estimates_equal(estimates: list[SlipAngleEstimate],
                           expected: list[PatchResult]) -> None:
    assert len(estimates) == len(expected)
    for got, result in zip(estimates, expected, strict=True):
        want = to_slip_angle_estimate(result, 'piezo_sensor')
        assert got.header == want.header
        np.testing.assert_array_equal([getattr(got, f) for f in FIELDS[:-1]],
                                      [getattr(want, f) for f in FIELDS[:-1]])
        assert got.message == want.message


def test_live_batches_give_analyze_trace_each_patch_once(data, ros):
    node, listener = start(data, *ros)
    batches = split_into_batches(data['trace'].time_s, data['trace'].voltage_v, RATE_HZ)
    publish(node, listener, batches)
    # What the node received, as one trace, through the offline library.
    expected = analyze_trace(np.concatenate([b.time_s for b in batches]),
                             np.concatenate([b.voltage_v for b in batches]), data['params'])
    assert listener.spin_until(lambda: len(listener.estimates) >= len(expected))
    listener.spin_until(lambda: False, timeout=0.2)  # nothing more arrives
    assert len(expected) == 4 and all(np.isfinite(r.mu) for r in expected)
    assert_estimates_equal(listener.estimates, expected)
    stamps = [e.header.stamp.sec + e.header.stamp.nanosec * 1e-9 for e in listener.estimates]
    assert stamps == pytest.approx(list(data['trace'].entry_times_s), abs=2e-3)


def test_sequence_gap_is_counted_in_diagnostics(data, ros):
    node, listener = start(data, *ros)
    batches = split_into_batches(data['trace'].time_s, data['trace'].voltage_v, RATE_HZ)
    publish(node, listener, batches[:20] + batches[21:30])
    assert node.stream.gaps == 1
    # a report made while the last batches were still being analysed can arrive after
    # them: wait for the one made after all 29
    assert listener.spin_until(lambda: listener.diagnostics
                               and listener.diagnostic_values()['samples'] == str(29 * 100))
    values = listener.diagnostic_values()
    assert values['gaps'] == '1'
    assert float(values['buffer_length_s']) == pytest.approx(0.899)  # restarted at 2.1 s
    assert values['patches_ok'] == str(len(listener.estimates)) == '1'  # the one at 0.4 s


def test_bag_input_publishes_every_patch_of_the_bag(data, ros):
    node, listener = start(data, *ros, input_bag=str(data['bag']))
    assert node.stream is None
    expected = analyze_trace(*read_trace_bag(data['bag']), data['params'])
    assert listener.spin_until(lambda: len(listener.estimates) >= len(expected))
    listener.spin_until(lambda: False, timeout=0.2)
    assert_estimates_equal(listener.estimates, expected)
    assert listener.spin_until(lambda: listener.diagnostics and listener.diagnostic_values()[
        'bag_results_pending'] == '0')
    assert listener.diagnostic_values()['patches_ok'] == '4'


def test_without_parameters_it_idles_and_reports_the_missing_reference(ros):
    context, executor = ros
    listener = Listener(context, executor)
    node = SlipAngleNode(context=context,
                         parameter_overrides=[Parameter('diagnostics_period_s', value=0.1)])
    executor.add_node(node)
    assert node.stream is None
    assert listener.spin_until(lambda: bool(listener.diagnostics))
    status = listener.diagnostics[-1].status[0]
    assert status.level == status.ERROR and 'no reference' in status.message


def test_yaml_defaults_are_the_declared_defaults(ros):
    context, _ = ros
    node = SlipAngleNode(context=context)
    config = yaml.safe_load((PACKAGE / 'config' / 'slip_angle.yaml').read_text())
    defaults = config['slip_angle_node']['ros__parameters']
    declared = {name: node.get_parameter(name).value for name, *_ in PARAMETERS}
    assert defaults == declared
    assert all(node.describe_parameter(name).read_only for name in declared)
    node.destroy_node()


@pytest.mark.parametrize(('extra', 'match'), [
    ({'reference_csv': '/nonexistent/zero.csv'}, 'reference_csv /nonexistent/zero.csv: .*No such'),
    ({'buffer_s': 2.0}, 'buffer_s = 2.0 s must exceed'),
    ({'buffer_s': -1.0}, 'bad parameter: .*out of range'),
    ({'buffer_s': 5}, "bad parameter: .*'buffer_s'.*INTEGER"),
    ({'input_bag': '/nonexistent/bag'}, 'input_bag /nonexistent/bag: .*missing'),
])
def test_bad_parameters_raise_clear_errors(data, ros, extra, match):
    with pytest.raises(ConfigurationError, match=match):
        SlipAngleNode(context=ros[0], parameter_overrides=overrides(data, **extra))


def test_main_exits_with_a_fatal_message(capfd):
    with pytest.raises(SystemExit) as exit_info:
        main(['--ros-args', '-p', 'reference_csv:=/nonexistent/zero.csv'])
    assert exit_info.value.code == CONFIG_EXIT_CODE != 0
    err = capfd.readouterr().err
    assert 'FATAL' in err and 'reference_csv /nonexistent/zero.csv' in err
    assert 'Traceback' not in err


def test_process_without_parameters_runs_until_sigint_and_exits_0(ros):
    listener = Listener(*ros)
    proc = subprocess.Popen([sys.executable, '-m', 'piezo_analysis.slip_angle_node'],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, 'PYTHONPATH': os.pathsep.join(sys.path)})
    try:
        # Its first diagnostics report shows that it is spinning.
        assert listener.spin_until(lambda: any(
            status.name.startswith('slip_angle_node') for array in listener.diagnostics
            for status in array.status), timeout=20)
    finally:
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=10)
    assert proc.returncode == 0, output
    assert 'no reference_csv configured' in output and 'Traceback' not in output

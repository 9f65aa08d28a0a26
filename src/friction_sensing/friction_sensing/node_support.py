"""ROS glue shared by the three friction nodes: parameters, QoS, health and main().

Each node declares the parameters of its own section of `config/friction.yaml` (the
installed defaults), so `--params-file` overrides work as for any ROS node, and builds
the same `PipelineConfig` that the offline command builds from that file. A parameter
change at runtime is validated by building a new configuration; an invalid value is
rejected with the library's message, a valid one restarts the stage. So does a restart of
the input stream (its sequence or time going back, or a gap of more than
`restart_gap_s`): nothing computed from the old stream carries over to the new one.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
import time
from typing import Any

from ament_index_python.packages import get_package_share_directory
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticStatus
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
import yaml

from friction_sensing.config_loader import WILDCARDS, pipeline_config_from_parameters
from friction_sensing.errors import ConfigError
from friction_sensing.pipeline import BAD_SAMPLE_FLAGS
from friction_sensing.pipeline_config import PipelineConfig
from friction_sensing.stream_health import StreamHealth
from snowplow_runtime.diagnostics import OK, WARN, DiagnosticsPublisher

NODE_PARAMETERS = ('reliable', 'diagnostics_period_s', 'input_timeout_s', 'restart_gap_s')
"""Parameters of the nodes themselves, not of the pipeline."""

RELIABLE_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)


def default_parameters_file() -> Path:
    return Path(get_package_share_directory('friction_sensing')) / 'config' / 'friction.yaml'


def _flatten(values: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def section_defaults(node_name: str) -> dict[str, Any]:
    """Dotted parameter names and defaults of `node_name` in the installed friction.yaml."""
    document = yaml.safe_load(default_parameters_file().read_text(encoding='utf-8'))
    merged: dict[str, Any] = {}
    for name in (*WILDCARDS, node_name):
        section = document.get(name) or {}
        merged.update(_flatten(section.get('ros__parameters') or {}))
    return merged


def unusable_count(flags: np.ndarray) -> int:
    """Samples of a batch whose force is unusable (saturated, non-finite, uncompensated)."""
    return int(np.count_nonzero(flags & BAD_SAMPLE_FLAGS))


class PipelineStageNode(Node):
    """A node running one stage of the friction pipeline on a topic."""

    def __init__(self, name: str, build_stage: Callable[[PipelineConfig], Any],
                 node_parameters: dict[str, tuple[Any, ParameterDescriptor]] | None = None,
                 descriptors: dict[str, ParameterDescriptor] | None = None,
                 **kwargs: Any) -> None:
        """`node_parameters`: the node's own read-only parameters, name: (default,
        descriptor), besides those of NODE_PARAMETERS; `descriptors`: descriptors of some
        of the pipeline's parameters (defaults from friction.yaml)."""
        super().__init__(name, **kwargs)
        self._build_stage = build_stage
        self._defaults = section_defaults(name)
        self._node_parameters = (*NODE_PARAMETERS, *(node_parameters or {}))
        try:
            for key, value in self._defaults.items():
                self.declare_parameter(key, value, (descriptors or {}).get(key))
            for key, (value, descriptor) in (node_parameters or {}).items():
                self.declare_parameter(key, value, descriptor)
            self._declare_node_parameters()
        except ParameterException as error:
            raise ConfigError(f'bad parameter: {error}') from None
        self.config = self._config({})
        self.stage = build_stage(self.config)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.stream_qos = RELIABLE_ALL if self.get_parameter('reliable').value \
            else qos_profile_sensor_data
        self._diagnostics = DiagnosticsPublisher(self)
        self.health = StreamHealth(
            self.get_parameter('input_timeout_s').value,
            round(self.get_parameter('restart_gap_s').value * self.config.sample_rate_hz))
        self._busy_s = 0.0
        self.create_timer(self.get_parameter('diagnostics_period_s').value, self._report)

    def _declare_node_parameters(self) -> None:
        self.declare_parameter('reliable', False, ParameterDescriptor(
            description='reliable keep-all QoS on the sample streams (lossless replay)',
            read_only=True))
        self.declare_parameter('diagnostics_period_s', 1.0, ParameterDescriptor(
            description='s between /diagnostics reports', read_only=True))
        self.declare_parameter('input_timeout_s', 0.5, ParameterDescriptor(
            description='s without input before /diagnostics warns', read_only=True))
        self.declare_parameter('restart_gap_s', 0.5, ParameterDescriptor(
            description='s of samples lost in one gap after which the stream counts as '
                        'restarted (the stage starts afresh)', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=60.0)]))

    def _config(self, changed: dict[str, Any]) -> PipelineConfig:
        values = {key: self.get_parameter(key).value for key in self._defaults}
        values.update(changed)
        return pipeline_config_from_parameters({self.get_name(): {'ros__parameters': values}})

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changed = {p.name: p.value for p in params if p.name in self._defaults}
        unknown = [p.name for p in params if p.name not in self._defaults
                   and p.name not in (*self._node_parameters, 'use_sim_time')]
        if unknown:
            return SetParametersResult(successful=False,
                                       reason=f'unknown parameter(s) {", ".join(unknown)}')
        if not changed:
            return SetParametersResult(successful=True)
        try:
            config = self._config(changed)
            stage = self._build_stage(config)
        except ConfigError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.config, self.stage = config, stage
        self.health.restart()
        self.get_logger().info(f'parameters changed, stage restarted: {changed}')
        self.on_stage_restart('parameters changed')
        return SetParametersResult(successful=True)

    def track(self, first_sequence: int, count: int, unusable: int, stamp: TimeMsg) -> None:
        """Count a batch, `unusable` of its samples, and any gap in the sequence before it;
        a restarted stream restarts the stage before the batch is processed."""
        stamp_s = stamp.sec + stamp.nanosec * 1e-9
        restarted = self.health.add(time.monotonic(), first_sequence, count, unusable, stamp_s)
        if restarted:
            self.stage = self._build_stage(self.config)
            self.get_logger().warning(f'input stream restarted ({restarted}): stage restarted')
            self.on_stage_restart(f'input stream restarted: {restarted}')

    def on_stage_restart(self, reason: str) -> None:
        """Called after the stage was rebuilt, for `reason`."""

    def extra_statuses(self) -> list[DiagnosticStatus]:
        """Further /diagnostics statuses of the node, published with the stage's."""
        return []

    def timed(self, work: Callable[[], Any]) -> Any:
        """Run `work`, adding its duration to the processing-time statistic."""
        start = time.perf_counter()
        try:
            return work()
        finally:
            self._busy_s += time.perf_counter() - start

    def _report(self) -> None:
        health = self.health.report(time.monotonic())
        batches = health.values['batches']
        per_batch_ms = 1e3 * self._busy_s / batches if batches else 0.0
        values = {**health.values, 'mean_processing_ms_per_batch': f'{per_batch_ms:.3f}'}
        self._diagnostics.publish(self._diagnostics.status(
            'friction pipeline stage', OK if health.ok else WARN, health.message,
            'friction_wheel', values), *self.extra_statuses())

    @property
    def diagnostics(self) -> DiagnosticsPublisher:
        return self._diagnostics

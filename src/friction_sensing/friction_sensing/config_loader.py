"""Build a ``PipelineConfig`` from a ROS 2 parameters YAML file.

The file has the ROS 2 layout ``<node_name>: {ros__parameters: {...}}``; ``/**`` holds
parameters for every node and a node's own section overrides them. Node names may carry
a namespace (``/plow/filter_node``). Parameters may be nested mappings or dotted names
(``biased_qmf.window_s``). Sections used:

- ``filter_node``: ``sample_rate_hz``, ``filter_type`` and the sections ``butterworth``,
  ``hann_mean``, ``biased_qmf``, ``accel_aided``, ``fused``, ``friction``, ``validity``,
  ``low_speed_smoothing``;
- ``steering_compensation_node``: the fields of ``SteeringCompensationConfig``;
- ``change_detector_node``: the fields of ``ChangeDetectorConfig``.

Other nodes are ignored (``unknown_sections`` names them). Unknown parameters in these
nodes raise ``ConfigError``, except the ROS built-ins in ``ROS_PARAMETERS`` and any names
passed as ``ignored``.
"""

from collections.abc import Collection, Mapping
import dataclasses
from pathlib import Path
import typing

import yaml

from friction_sensing.errors import ConfigError
from friction_sensing.pipeline_config import PipelineConfig

FILTER_NODE = 'filter_node'
STEERING_NODE = 'steering_compensation_node'
DETECTOR_NODE = 'change_detector_node'
NODES = (FILTER_NODE, STEERING_NODE, DETECTOR_NODE)
WILDCARDS = ('/**', '**')
ROS_PARAMETERS = frozenset({'use_sim_time'})
PIPELINE_SECTIONS = ('friction', 'validity', 'low_speed_smoothing')
RENAMED = {'mu_threshold': 'mu_on_below', 'mu_threshold_off': 'mu_off_at'}
"""Former parameter names: the change detector's §3.2 rule now has the controller's."""


def load_pipeline_config(path: str | Path, ignored: Collection[str] = ()) -> PipelineConfig:
    """Read a ROS 2 parameters file and return the validated pipeline configuration."""
    return pipeline_config_from_parameters(read_parameters_file(path), ignored)


def read_parameters_file(path: str | Path) -> object:
    """The parsed YAML document of a parameters file."""
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as error:
        raise ConfigError(f'cannot read parameters file {path}: {error.strerror}') from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ConfigError(f'parameters file {path} is not valid YAML: {error}') from None
    return document


def unknown_sections(document: object) -> list[str]:
    """The sections of a parameters document that name none of the pipeline's nodes."""
    if not isinstance(document, Mapping):
        return []
    return [
        str(name)
        for name in document
        if str(name) not in WILDCARDS and _node_name(name) not in NODES
    ]


def pipeline_config_from_parameters(
    document: object, ignored: Collection[str] = ()
) -> PipelineConfig:
    """Build the configuration from an already parsed parameters document."""
    if not isinstance(document, Mapping):
        raise ConfigError('parameters file must map node names to {ros__parameters: ...}')
    skip = ROS_PARAMETERS | frozenset(ignored)
    common: dict[str, object] = {}
    nodes: dict[str, dict[str, object]] = {}
    for name, section in document.items():
        parameters = _ros_parameters(str(name), section)
        if str(name) in WILDCARDS:
            common.update(parameters)
        else:
            nodes.setdefault(_node_name(name), {}).update(parameters)
    merged = {node: _nest({**common, **nodes.get(node, {})}, skip) for node in NODES}
    rates = {node: p.pop('sample_rate_hz') for node, p in merged.items() if 'sample_rate_hz' in p}
    if len(set(rates.values())) > 1:
        raise ConfigError(f'sample_rate_hz differs between nodes: {rates}')
    filter_parameters = merged[FILTER_NODE]
    pipeline_sections = {
        key: filter_parameters.pop(key) for key in PIPELINE_SECTIONS if key in filter_parameters
    }
    top: dict[str, object] = {
        **pipeline_sections,
        'filter': filter_parameters,
        'steering': merged[STEERING_NODE],
        'detector': merged[DETECTOR_NODE],
    }
    if rates:
        top['sample_rate_hz'] = next(iter(rates.values()))
    return _build(PipelineConfig, top, '')


def _node_name(section: object) -> str:
    """``/plow/filter_node`` -> ``filter_node``."""
    return str(section).rstrip('/').split('/')[-1]


def _ros_parameters(name: str, section: object) -> dict[str, object]:
    if not isinstance(section, Mapping) or 'ros__parameters' not in section:
        raise ConfigError(f"section {name!r} must contain 'ros__parameters'")
    parameters = section['ros__parameters']
    if parameters is None:
        return {}
    if not isinstance(parameters, Mapping):
        raise ConfigError(f'{name}.ros__parameters must be a mapping')
    return dict(parameters)


def _nest(parameters: Mapping[str, object], skip: Collection[str]) -> dict[str, object]:
    """Turn dotted names and nested mappings into one nested dict, dropping ``skip``."""
    nested: dict[str, object] = {}
    for key, value in parameters.items():
        if key in skip:
            continue
        parts = str(key).split('.')
        target = nested
        for part in parts[:-1]:
            child = target.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f'parameter {key!r} conflicts with {part!r}')
            target = child
        if isinstance(value, Mapping):
            existing = target.setdefault(parts[-1], {})
            if not isinstance(existing, dict):
                raise ConfigError(f'parameter {key!r} is given twice')
            existing.update(_nest(value, ()))
        else:
            target[parts[-1]] = value
    return nested


def _build(cls: type, values: object, prefix: str) -> typing.Any:
    """Instantiate dataclass ``cls`` from a mapping, checking names and value types."""
    if not isinstance(values, Mapping):
        raise ConfigError(f'{prefix.rstrip(".") or "parameters"} must be a mapping')
    hints = typing.get_type_hints(cls)
    names = {item.name for item in dataclasses.fields(cls)}
    kwargs: dict[str, object] = {}
    for key, value in values.items():
        if key not in names:
            renamed = f' (now {RENAMED[key]})' if RENAMED.get(key) in names else ''
            raise ConfigError(f'unknown parameter {prefix}{key}{renamed}')
        kwargs[key] = _convert(hints[key], value, f'{prefix}{key}')
    return cls(**kwargs)


def _convert(kind: object, value: object, name: str) -> object:
    if isinstance(kind, type) and dataclasses.is_dataclass(kind):
        return _build(kind, value, f'{name}.')
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if typing.get_origin(kind) is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f'{name} must be a list, got {value!r}')
        return tuple(value)
    if isinstance(kind, type) and not isinstance(value, kind):
        raise ConfigError(f'{name} must be of type {kind.__name__}, got {value!r}')
    return value

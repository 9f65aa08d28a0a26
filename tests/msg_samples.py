"""Deterministic, fully populated instances of every friction_msgs message.

Each field gets a distinct value chosen to catch lossy transport: doubles that are not
short decimals, integers at the top of their range, non-ASCII strings, arrays of
several elements. Used by the DDS and rosbag round-trip tests.
"""

from __future__ import annotations

import array
import importlib
import math
from pathlib import Path
from typing import Any

MESSAGE_TYPES = (
    'WheelSamples', 'FrictionEstimate', 'FrictionDecision', 'SurfaceChangeEvent',
    'ApplicationCommand', 'ApplicatorState', 'PiezoVoltage', 'SlipAngleEstimate',
    'SteeringWheelAngle', 'TreatmentSegment', 'MaterialTotals', 'ControllerStatus',
)

_INT_MAX = {'uint8': 2**8 - 1, 'uint16': 2**16 - 1, 'uint32': 2**32 - 1, 'uint64': 2**64 - 1,
            'int8': 2**7 - 1, 'int16': 2**15 - 1, 'int32': 2**31 - 1, 'int64': 2**63 - 1}


def message_class(name: str, package: str = 'friction_msgs') -> type:
    """The generated Python class of `package/msg/name`."""
    return getattr(importlib.import_module(f'{package}.msg'), name)


def _value(field_type: str, k: int) -> Any:
    if field_type in ('double', 'float'):
        return math.pi * k if field_type == 'double' else float(k) + 0.5
    if field_type in _INT_MAX:
        return _INT_MAX[field_type] - k
    if field_type == 'boolean':
        return True  # the default is False
    if field_type == 'string':
        return f'field {k}: µ < 0.6, −12.5 °C'
    raise ValueError(f'no sample value for field type {field_type}')


def populate(msg: Any, seed: int = 1) -> Any:
    """Fill every field of `msg` (recursively) with values derived from `seed`."""
    for k, (field, field_type) in enumerate(msg.get_fields_and_field_types().items(),
                                            start=seed):
        if field_type.startswith('sequence<'):
            inner = field_type[len('sequence<'):-1]
            values = [_value(inner, k + i) for i in range(5)]
            if inner == 'uint8':
                values = [v % 256 for v in values]
            setattr(msg, field, values)
        elif '/' in field_type:
            populate(getattr(msg, field), seed=k * 7)
        else:
            setattr(msg, field, _value(field_type, k))
    return msg


def as_plain(msg: Any) -> dict[str, Any]:
    """A message as nested dicts and lists of plain Python values."""
    out: dict[str, Any] = {}
    for field, field_type in msg.get_fields_and_field_types().items():
        value = getattr(msg, field)
        if '/' in field_type and not field_type.startswith('sequence<'):
            out[field] = as_plain(value)
        elif isinstance(value, (array.array, list, tuple, bytes)):
            out[field] = list(value)
        elif hasattr(value, 'tolist'):
            out[field] = value.tolist()
        else:
            out[field] = value
    return out


def sample(name: str) -> Any:
    """A populated instance of friction_msgs/msg/`name`."""
    return populate(message_class(name)(), seed=len(name))


def topic_for(name: str) -> str:
    """Topic the round-trip peers use for one message type."""
    return f'/roundtrip/{name}'


def msg_files(msg_dir: Path) -> dict[str, Path]:
    """The package's own .msg files by type name."""
    return {p.stem: p for p in sorted(msg_dir.glob('*.msg'))}

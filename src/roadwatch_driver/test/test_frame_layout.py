"""Tests of the table-driven frame layout (report §3.1: the frame format is a parameter)."""

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from roadwatch_driver.errors import LayoutError
from roadwatch_driver.frame_layout import DEFAULT_LAYOUT, FieldSpec, FrameLayout

CONFIG_DIR = Path(__file__).resolve().parents[1] / 'config'


def default_dict() -> dict[str, Any]:
    return copy.deepcopy(DEFAULT_LAYOUT.to_dict())


def test_default_layout_geometry() -> None:
    layout = DEFAULT_LAYOUT
    assert layout.frame_length == 14            # $ + 8 digits + * + 2 digits + CR LF
    assert layout.body_length == 11
    assert layout.payload_slice == slice(0, 8)
    assert layout.separator_slice == slice(8, 9)
    assert layout.checksum_slice == slice(9, 11)
    assert [(spec.name, where) for spec, where in layout.field_slices] == [
        ('air_temperature', slice(0, 4)), ('pavement_temperature', slice(4, 8))]
    air = layout.field('air_temperature')
    assert (air.min_counts, air.max_counts) == (-32768, 32767)
    assert air.counts_from_raw(0xFFD8) == -40
    assert air.raw_from_counts(-40) == 0xFFD8


def test_prefix_checksum_geometry() -> None:
    data = default_dict() | {'checksum_position': 'prefix', 'checksum_separator': ':'}
    layout = FrameLayout.from_dict(data)
    assert layout.checksum_slice == slice(0, 2)
    assert layout.separator_slice == slice(2, 3)
    assert layout.payload_slice == slice(3, 11)


def test_dict_and_parameter_round_trips() -> None:
    assert FrameLayout.from_dict(DEFAULT_LAYOUT.to_dict()) == DEFAULT_LAYOUT
    parameters = DEFAULT_LAYOUT.to_parameters()
    assert parameters['fields.pavement_temperature.scale'] == 0.1
    assert parameters['field_order'] == ['air_temperature', 'pavement_temperature']
    assert FrameLayout.from_parameters(parameters) == DEFAULT_LAYOUT


def test_shipped_parameter_file_has_the_default_layout() -> None:
    data = yaml.safe_load((CONFIG_DIR / 'roadwatch.yaml').read_text())
    layout = data['roadwatch_node']['ros__parameters']['layout']
    assert FrameLayout.from_dict(layout) == DEFAULT_LAYOUT


def test_fields_as_list_and_escaped_markers() -> None:
    layout = FrameLayout.from_dict({
        'start_marker': '\\x02', 'terminator': '\\r\\n', 'checksum_kind': 'none',
        'checksum_separator': '',
        'fields': [
            {'name': 'pavement_temperature', 'hex_digits': 3, 'signed': False, 'unit': 'C'},
            {'name': 'air_temperature', 'hex_digits': 2, 'unit': '°F', 'valid_max': 150},
        ],
    })
    assert layout.start_marker == b'\x02'
    assert layout.terminator == b'\r\n'
    assert [spec.name for spec in layout.fields] == ['pavement_temperature', 'air_temperature']
    assert layout.field('pavement_temperature').unit == 'degC'
    assert layout.field('air_temperature') == FieldSpec(
        'air_temperature', 2, signed=True, unit='degF', valid_max=150.0)
    assert layout.frame_length == 1 + 5 + 2


def test_missing_framing_keys_take_the_defaults() -> None:
    data = default_dict()
    for key in ('start_marker', 'terminator', 'checksum_kind', 'checksum_separator'):
        del data[key]
    assert FrameLayout.from_dict(data) == DEFAULT_LAYOUT


def _set(path: str, value: Any) -> dict[str, Any]:
    data = default_dict()
    node = data
    *parents, leaf = path.split('/')
    for part in parents:
        node = node[part]
    if value is KeyError:
        del node[leaf]
    else:
        node[leaf] = value
    return data


AIR = 'fields/air_temperature/'


@pytest.mark.parametrize(('data', 'message'), [
    (_set('colour', 'red'), 'unknown layout key'),
    (_set('fields', KeyError), "needs 'fields'"),
    (_set('start_marker', 'A'), 'start_marker must not contain hex digits'),
    (_set('terminator', ''), 'terminator must not be empty'),
    (_set('terminator', '*\n'), 'terminator and checksum_separator must not share'),
    (_set('start_marker', 'é'), 'must be ASCII'),
    (_set('start_marker', '\\x4'), 'invalid escape'),
    (_set('checksum_kind', 'crc16'), 'checksum_kind must be one of'),
    (_set('checksum_position', 'middle'), 'checksum_position must be one of'),
    (_set('checksum_kind', 'none'), "separator must be empty when checksum_kind is 'none'"),
    (_set('encoding', 'utf-8'), "encoding must be 'ascii'"),
    (_set('field_order', ['air_temperature']), 'not listed in field_order'),
    (_set('field_order', KeyError), "needs 'field_order'"),
    (_set('field_order', 'air_temperature'), 'field_order must be a list'),
    (_set(AIR + 'hex_digits', 0), 'hex_digits must be 1..16'),
    (_set(AIR + 'hex_digits', 17), 'hex_digits must be 1..16'),
    (_set(AIR + 'hex_digits', 4.0), 'hex_digits must be an integer'),
    (_set(AIR + 'hex_digits', KeyError), "needs 'name' and 'hex_digits'"),
    (_set(AIR + 'scale', 0.0), 'scale must be finite and non-zero'),
    (_set(AIR + 'scale', True), 'scale must be a number'),
    (_set(AIR + 'signed', 'yes'), 'signed must be true or false'),
    (_set(AIR + 'valid_min', 200.0), 'need valid_min < valid_max'),
    (_set(AIR + 'unit', 'kelvin'), 'unknown temperature unit'),
    (_set(AIR + 'unit', 'none'), "'air_temperature' needs a temperature unit"),
    (_set(AIR + 'gain', 2.0), 'unknown field'),
    (_set(AIR + 'name', 'other'), 'conflicting name'),
])
def test_invalid_layouts_are_rejected_clearly(data: dict[str, Any], message: str) -> None:
    with pytest.raises(LayoutError, match=message):
        FrameLayout.from_dict(data)


def test_required_and_duplicate_fields() -> None:
    fields = [{'name': 'air_temperature', 'hex_digits': 4},
              {'name': 'air_temperature', 'hex_digits': 4}]
    with pytest.raises(LayoutError, match='duplicate field'):
        FrameLayout.from_dict({'fields': fields})
    with pytest.raises(LayoutError, match="needs a field named 'pavement_temperature'"):
        FrameLayout.from_dict({'fields': fields[:1]})


def test_conflicting_flat_parameters() -> None:
    parameters = DEFAULT_LAYOUT.to_parameters() | {'fields.air_temperature': 3}
    with pytest.raises(LayoutError, match='conflicts'):
        FrameLayout.from_parameters(parameters)

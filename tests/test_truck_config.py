"""config/truck.yaml and the launch file describe the graph the README documents.

ROS ignores a parameter a node never declared, so a misspelt name in the truck file
would go unnoticed on the truck: each node is started with the file here, and every
name in its section must come back as one of its parameters, with the file's value.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
import yaml

from node_processes import WORKSPACE, interrupt, start
from snowplow_graph import TRUCK_GRAPH
from topic_probe import TopicProbe
from workspace import readme_executables

TRUCK = WORKSPACE / 'config' / 'truck.yaml'
# hardware the test machine does not have, replaced by the simulated equivalents
SIMULATED = {
    'daq_node': ['source:=sim'],
    'relay_node': ['backend:=sim'],
    'roadwatch_node': ['port:=/nonexistent/ttyUSB0'],
}


def flatten(values: dict, prefix: str = '') -> dict:
    flat = {}
    for key, value in values.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def truck_sections() -> dict[str, dict]:
    document = yaml.safe_load(TRUCK.read_text())
    return {name: flatten(section['ros__parameters']) for name, section in document.items()}


def test_the_graph_is_the_readme_node_table_and_the_truck_file():
    documented = readme_executables('Nodes')
    assert set(TRUCK_GRAPH) == set(documented) - {('piezo_analysis', 'slip_angle_node')}
    assert set(truck_sections()) == {name for _, name in TRUCK_GRAPH}


def test_the_launch_file_starts_the_graph_with_the_truck_file():
    pytest.importorskip('launch_ros', reason='launch is part of a full Jazzy install')
    import runpy
    description = runpy.run_path(str(WORKSPACE / 'launch' / 'snowplow.launch.py'))[
        'generate_launch_description']()
    names = [entity.node_executable for entity in description.entities[1:]]
    assert names == [name for _, name in TRUCK_GRAPH]


@pytest.mark.parametrize(('package', 'name'), TRUCK_GRAPH,
                         ids=[name for _, name in TRUCK_GRAPH])
def test_every_truck_parameter_is_declared_and_applied(package, name):
    expected = truck_sections()[name]
    overrides = [arg for value in SIMULATED.get(name, []) for arg in ('-p', value)]
    proc = start(package, name, '--ros-args', '--params-file', str(TRUCK), *overrides)
    try:
        with TopicProbe('truck_probe') as probe:
            response = probe.call(GetParameters, f'/{name}/get_parameters',
                                  GetParameters.Request(names=list(expected)))
            values = [parameter_value_to_python(v) for v in response.values]
    finally:
        code, out = interrupt(proc)
    assert code == 0, out
    replaced = {arg.split(':=')[0] for arg in SIMULATED.get(name, [])}
    for (key, want), got in zip(expected.items(), values, strict=True):
        assert got is not None, f'{name} does not declare {key!r} (misspelt in truck.yaml?)'
        if key not in replaced:
            assert got == want, f'{name}.{key}: {got!r} != {want!r}'


def test_truck_file_is_a_valid_offline_parameter_file(tmp_path: Path):
    from friction_sensing.config_loader import load_pipeline_config

    config = load_pipeline_config(TRUCK)
    assert config.detector.mu_threshold == truck_sections()['change_detector_node'][
        'mu_threshold']

"""config/truck.yaml and the launch file describe the graph the README documents.

ROS ignores a parameter a node never declared, so a misspelt name in the truck file
would go unnoticed on the truck: each node is started with the file here, and every
name in its section must come back as one of its parameters, with the file's value.
"""

from __future__ import annotations

from pathlib import Path
import runpy
import sys
import tempfile
import types

import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
import yaml

from snowplow_runtime.node_main import CONFIG_EXIT_CODE
from snowplow_runtime.respawn import respawn_delay_s

from node_processes import WORKSPACE, interrupt, start
from snowplow_graph import OPTIONAL, TRUCK_GRAPH
from topic_probe import TopicProbe
from workspace import readme_executables

TRUCK = WORKSPACE / 'config' / 'truck.yaml'
LAUNCH_FILE = WORKSPACE / 'launch' / 'snowplow.launch.py'
# hardware the test machine does not have, replaced by the simulated equivalents
SIMULATED = {
    'daq_node': ['source:=sim'],
    'treatment_logger_node': [
        f'record_file:={Path(tempfile.gettempdir()) / "truck_config_shift.gpkg"}'],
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
    assert set(TRUCK_GRAPH) == set(documented) - {('piezo_analysis', 'slip_angle_node'),
                                                  *OPTIONAL}
    assert set(truck_sections()) == {name for _, name in TRUCK_GRAPH}


def test_the_driver_confirms_crossings_of_the_controllers_line():
    """roadwatch_node's pavement_on_below_f is controller_node's, in the truck file and in
    the packages' defaults."""
    assert (truck_sections()['roadwatch_node']['pavement_on_below_f']
            == truck_sections()['controller_node']['pavement_on_below_f'])
    def default(package: str, file: str, node: str) -> float:
        path = WORKSPACE / 'src' / package / 'config' / file
        return yaml.safe_load(path.read_text())[node]['ros__parameters']['pavement_on_below_f']

    assert (default('roadwatch_driver', 'roadwatch.yaml', 'roadwatch_node')
            == default('applicator_control', 'controller.yaml', 'controller_node'))


def test_the_detector_and_the_controller_share_one_low_friction_rule():
    """Report §3.2 once: the change detector's mu_on_below and mu_off_at are
    controller_node's, in the truck file and in the packages' defaults, and those defaults
    are snowplow_runtime's."""
    from snowplow_runtime.friction_decision import MU_OFF_AT, MU_ON_BELOW

    truck = truck_sections()
    rule = ('mu_on_below', 'mu_off_at')
    assert [truck['change_detector_node'][k] for k in rule] \
        == [truck['controller_node'][k] for k in rule]

    def defaults(package: str, file: str, node: str) -> list[float]:
        path = WORKSPACE / 'src' / package / 'config' / file
        parameters = yaml.safe_load(path.read_text())[node]['ros__parameters']
        return [flatten(parameters)[k] for k in rule]

    assert defaults('friction_sensing', 'friction.yaml', 'change_detector_node') \
        == defaults('applicator_control', 'controller.yaml', 'controller_node') \
        == [MU_ON_BELOW, MU_OFF_AT]


def test_the_launch_file_starts_the_graph_with_the_truck_file():
    pytest.importorskip('launch_ros', reason='launch is part of a full Jazzy install')
    from launch_ros.actions import Node
    description = runpy.run_path(str(LAUNCH_FILE))['generate_launch_description']()
    names = [entity.node_executable for entity in description.entities
             if isinstance(entity, Node)]
    assert names == [name for _, name in TRUCK_GRAPH]


class Recorded:
    """A launch class that keeps what it was constructed with."""

    def __init__(self, *args, **kwargs) -> None:
        self.args, self.kwargs = args, kwargs


LAUNCH_NAMES = {
    'launch': ['LaunchContext', 'LaunchDescription'],
    'launch.actions': ['DeclareLaunchArgument', 'RegisterEventHandler', 'TimerAction'],
    'launch.event_handlers': ['OnProcessExit'],
    'launch.events.process': ['ProcessExited'],
    'launch.substitutions': ['LaunchConfiguration'],
    'launch_ros.actions': ['Node'],
}


@pytest.fixture
def described(monkeypatch: pytest.MonkeyPatch) -> tuple[list, dict[str, type]]:
    """The launch file's entities, built with recording stand-ins for launch and launch_ros
    (neither is installable here): its own logic runs, launch's does not."""
    classes = {}
    for module_name in ['launch.events', 'launch_ros', *LAUNCH_NAMES]:
        module = types.ModuleType(module_name)
        for name in LAUNCH_NAMES.get(module_name, []):
            classes[name] = type(name, (Recorded,), {})
            setattr(module, name, classes[name])
        monkeypatch.setitem(sys.modules, module_name, module)
    description = runpy.run_path(str(LAUNCH_FILE))['generate_launch_description']()
    assert isinstance(description, classes['LaunchDescription'])
    return description.args[0], classes


def exit_event(returncode: int, shutting_down: bool = False):
    return (types.SimpleNamespace(returncode=returncode),
            types.SimpleNamespace(is_shutdown=shutting_down))


def test_every_launch_argument_is_described(described):
    entities, classes = described
    arguments = [e for e in entities if isinstance(e, classes['DeclareLaunchArgument'])]
    assert [a.args[0] for a in arguments] == ['params_file']
    for argument in arguments:
        assert len(argument.kwargs.get('description', '')) > 20, argument.args
    assert Path(arguments[0].kwargs['default_value']) == TRUCK


def test_the_launch_file_supervises_every_node_of_the_graph(described):
    entities, classes = described
    nodes = [e for e in entities if isinstance(e, classes['Node'])]
    assert [n.kwargs['executable'] for n in nodes] == [name for _, name in TRUCK_GRAPH]
    handlers = [e.args[0] for e in entities if isinstance(e, classes['RegisterEventHandler'])]
    assert [h.kwargs['target_action'] for h in handlers] == nodes
    for node in nodes:
        assert not node.kwargs.get('respawn'), 'launch_ros respawns on every exit'


def test_a_crash_is_restarted_later_each_time_and_a_fatal_configuration_error_never(described):
    entities, classes = described
    handler = next(e.args[0] for e in entities if isinstance(e, classes['RegisterEventHandler']))
    name = handler.kwargs['target_action'].kwargs['executable']
    assert handler.kwargs['on_exit'](*exit_event(CONFIG_EXIT_CODE)) is None
    assert handler.kwargs['on_exit'](*exit_event(0)) is None
    assert handler.kwargs['on_exit'](*exit_event(-9, shutting_down=True)) is None
    periods = []
    for _ in range(3):
        timer = handler.kwargs['on_exit'](*exit_event(-9))
        assert isinstance(timer, classes['TimerAction'])
        periods.append(timer.kwargs['period'])
        node, register = timer.kwargs['actions']
        assert node.kwargs['executable'] == name
        handler = register.args[0]
        assert handler.kwargs['target_action'] is node
    assert periods == [respawn_delay_s(-9, restarts) for restarts in range(3)]
    assert periods[0] < periods[1] < periods[2]
    assert handler.kwargs['on_exit'](*exit_event(CONFIG_EXIT_CODE)) is None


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
    assert config.detector.mu_on_below == truck_sections()['change_detector_node'][
        'mu_on_below']

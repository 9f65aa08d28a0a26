"""Start the whole snowplow graph with one parameter file (a full ROS 2 Jazzy install).

    ros2 launch launch/snowplow.launch.py [params_file:=config/truck.yaml]

Each node is the same executable `ros2 run` starts, with the same parameter file. A node
that crashes is started again after a delay that grows (snowplow_runtime.respawn); one that
stopped on a bad setting or an absent device (its FATAL line, exit code 1) stays stopped.
"""

from pathlib import Path
import sys

from launch.actions import DeclareLaunchArgument, RegisterEventHandler, TimerAction
from launch.event_handlers import OnProcessExit
from launch.events.process import ProcessExited
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchContext, LaunchDescription
from snowplow_runtime.respawn import respawn_delay_s

WORKSPACE = Path(__file__).resolve().parents[1]
DEFAULT_PARAMS = WORKSPACE / 'config' / 'truck.yaml'
sys.path.insert(0, str(WORKSPACE / 'scripts'))
from snowplow_graph import TRUCK_GRAPH  # noqa: E402  (the one list of the truck's nodes)


def supervised(package: str, name: str, params: LaunchConfiguration, restarts: int = 0) -> list:
    """The node, and the handler that starts it again if it crashes."""
    node = Node(package=package, executable=name, name=name, parameters=[params],
                output='screen')

    def on_exit(event: ProcessExited, context: LaunchContext) -> TimerAction | None:
        delay = None if context.is_shutdown else respawn_delay_s(event.returncode, restarts)
        if delay is None:
            return None
        return TimerAction(period=delay,
                           actions=supervised(package, name, params, restarts + 1))

    return [node, RegisterEventHandler(OnProcessExit(target_action=node, on_exit=on_exit))]


def generate_launch_description() -> LaunchDescription:
    params = LaunchConfiguration('params_file')
    return LaunchDescription([
        DeclareLaunchArgument(
            'params_file', default_value=str(DEFAULT_PARAMS),
            description='YAML parameter file of every node of the graph (config/truck.yaml: '
                        'the truck; a node ignores the sections of the others)'),
        *(entity for package, name in TRUCK_GRAPH for entity in supervised(package, name, params)),
    ])

"""Start the whole snowplow graph with one parameter file (a full ROS 2 Jazzy install).

    ros2 launch launch/snowplow.launch.py [params_file:=config/truck.yaml]

Each node is the same executable `ros2 run` starts, with the same parameter file.
"""

from pathlib import Path
import sys

from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

WORKSPACE = Path(__file__).resolve().parents[1]
DEFAULT_PARAMS = WORKSPACE / 'config' / 'truck.yaml'
sys.path.insert(0, str(WORKSPACE / 'scripts'))
from snowplow_graph import TRUCK_GRAPH  # noqa: E402  (the one list of the truck's nodes)


def generate_launch_description() -> LaunchDescription:
    params = LaunchConfiguration('params_file')
    nodes = [Node(package=package, executable=name, name=name, parameters=[params],
                  output='screen', respawn=True, respawn_delay=2.0)
             for package, name in TRUCK_GRAPH]
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=str(DEFAULT_PARAMS)),
        *nodes,
    ])

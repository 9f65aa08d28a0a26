"""Every node the README tells users to `ros2 run` is installed, starts and stops cleanly."""

import pytest
import rclpy

from node_processes import INSTALL, executable, finish, interrupt, start, wait_until
from workspace import readme_executables

NODES = readme_executables('Nodes')


def installed_executables():
    """All executables the workspace installs for `ros2 run`, as (package, name)."""
    return sorted((exe.parent.name, exe.name) for exe in INSTALL.glob('*/lib/*/*')
                  if exe.is_file() and exe.stat().st_mode & 0o111)


def test_readme_documents_exactly_the_installed_executables():
    assert NODES, 'README names no node to `ros2 run`'
    documented = NODES + readme_executables('Tools')
    assert sorted(documented) == installed_executables()


@pytest.mark.parametrize(('package', 'name'), NODES, ids=[n for _, n in NODES])
def test_node_starts_and_stops_on_sigint(package, name, ros_context):
    assert executable(package, name).is_file(), f'{executable(package, name)} missing'
    probe = rclpy.create_node('executable_probe', context=ros_context)
    proc = start(package, name)
    try:
        def running():
            assert proc.poll() is None, finish(proc)[1]
            return name in probe.get_node_names()
        assert wait_until(running, timeout=30), f'{name} never joined the ROS graph'
    finally:
        code, output = interrupt(proc)
        probe.destroy_node()
    assert code == 0, output
    assert 'Traceback' not in output, output

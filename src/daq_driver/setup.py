from glob import glob

from setuptools import find_packages, setup

package_name = 'daq_driver'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/scenarios', glob('scenarios/*.yaml')),
    ],
    package_data={package_name: ['*.dbc']},
    # the nodes: scripts that catch SIGINT/SIGTERM first (a console_scripts wrapper
    # imports importlib.metadata before it), snowplow_runtime/stop_signals.py
    scripts=['scripts/daq_node', 'scripts/record', 'scripts/play', 'scripts/vehicle_bus_node',
             'scripts/gnss_node'],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Snowplow friction team',
    maintainer_email='snowplow-friction@example.com',
    description=(
        'Friction-wheel data acquisition: load cell and dual-axis accelerometer at 400 Hz '
        'from a simulator, CSV, rosbag or a Sensoray 626 through comedi.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'simulate = daq_driver.scenario_export:main',
        ],
    },
)

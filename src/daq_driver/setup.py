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
            'daq_node = daq_driver.daq_node:main',
            'simulate = daq_driver.scenario_export:main',
            'record = daq_driver.bag_recorder:main',
            'play = daq_driver.bag_player:main',
            'vehicle_bus_node = daq_driver.vehicle_bus_node:main',
            'gnss_node = daq_driver.gnss_node:main',
        ],
    },
)

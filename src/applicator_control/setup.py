from glob import glob

from setuptools import find_packages, setup

package_name = 'applicator_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'bench']),
    package_data={package_name: ['data/*.csv'],
                  f'{package_name}.cab_display': ['static/*']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    # the nodes: scripts that catch SIGINT/SIGTERM first (a console_scripts wrapper
    # imports importlib.metadata before it), snowplow_runtime/stop_signals.py
    scripts=['scripts/controller_node', 'scripts/relay_node', 'scripts/treatment_logger_node',
             'scripts/cab_display_node', 'scripts/fleet_link_node'],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Snowplow friction team',
    maintainer_email='snowplow-friction@example.com',
    description=(
        'De-icing applicator control law (pavement temperature and friction, MnDOT rates, '
        'L/V timing), the fail-safe relay output node and the georeferenced treatment '
        'record with its shift report.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'shift_report = applicator_control.treatment_record.shift_report:main',
            'fleet_map_service = applicator_control.fleet.fleet_map_service:main',
        ],
    },
)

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
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Snowplow friction team',
    maintainer_email='snowplow-friction@example.com',
    description=(
        'De-icing applicator control law (pavement temperature and friction, MnDOT rates, '
        'L/V timing) and the fail-safe relay output node.'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller_node = applicator_control.controller_node:main',
            'relay_node = applicator_control.relay_node:main',
            'cab_display_node = applicator_control.cab_display.node:main',
        ],
    },
)

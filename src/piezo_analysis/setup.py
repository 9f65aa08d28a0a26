from glob import glob

from setuptools import find_packages, setup

package_name = 'piezo_analysis'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    # the nodes: scripts that catch SIGINT/SIGTERM first (a console_scripts wrapper
    # imports importlib.metadata before it), snowplow_runtime/stop_signals.py
    scripts=['scripts/slip_angle_node'],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Snowplow friction team',
    maintainer_email='snowplow-friction@example.com',
    description=(
        'Offline in-tire piezo sensor analysis: contact patch, slip angle and friction '
        '(report chapters 5-8).'
    ),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'analyze = piezo_analysis.analyze_cli:main',
        ],
    },
)

from setuptools import find_packages, setup

package_name = 'snowplow_runtime'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Snowplow friction team',
    maintainer_email='snowplow-friction@example.com',
    description=(
        'What every node of the snowplow graph shares: its main(), its /diagnostics '
        'reporter and the unit conversions at the edges.'
    ),
    license='Apache-2.0',
)

"""ament_python package quad_recording; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_recording'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common', 'quad_ros'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('Recorder node writing the graph to rosbag2 bags, and the bag reader (MCAP, '
                 'sqlite3, truncated-file salvage).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = quad_recording.recorder_node:main',
        ],
    },
)

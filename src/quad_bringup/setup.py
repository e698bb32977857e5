"""ament_python package quad_bringup; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['numpy', 'matplotlib', 'pyyaml', 'rosbags>=0.11,<0.12', 'pillow', 'quad_common', 'quad_sim', 'quad_wind', 'quad_control'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description='No-ROS closed loop, graph launcher, rosbag recorder, offline analysis, benchmark and sweeps of the quadrotor ESO-MPC stack.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = quad_bringup.recorder_node:main',
            'quad-analyze = quad_bringup.analyze:main',
            'quad-run = quad_bringup.launch:main',
            'quad-bench = quad_bringup.bench:main',
            'quad-sweep = quad_bringup.sweep:main',
        ],
    },
)

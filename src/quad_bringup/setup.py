"""ament_python package quad_bringup; also installs with plain pip.

The scenario files (``config/*.yaml``, ``config/presets/*.yaml``) are installed to
``share/quad_bringup/config``, where ``quad_bringup.scenario.config_dir`` finds them through
the ament index (colcon) or under ``sys.prefix`` (plain pip).
"""
from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_bringup'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', sorted(glob('config/*.yaml'))),
        ('share/' + package_name + '/config/presets', sorted(glob('config/presets/*.yaml'))),
    ],
    install_requires=['quad_common', 'quad_ros', 'quad_sim', 'quad_wind', 'quad_control',
                      'quad_batch', 'quad_recording', 'quad_analysis'],
    extras_require={'test': ['pytest'], 'sweep': ['dask[distributed]>=2024.1']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('Launcher (processes, one process, no ROS), scenarios, the no-ROS loop, the '
                 'in-process graph and sweeps of the quadrotor ESO-MPC stack.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'quad-run = quad_bringup.entry:main',
            'quad-sweep = quad_bringup.sweep:main',
        ],
    },
)

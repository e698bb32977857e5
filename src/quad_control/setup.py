"""ament_python package quad_control; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_control'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common', 'quad_ros'],
    extras_require={'test': ['pytest'], 'osqp': ['osqp>=1.0,<2']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('Reference trajectories, extended state observers, MPC, the position and '
                 "attitude laws (the paper's ESO-MPC and baselines) and their nodes."),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'reference = quad_control.reference_node:main',
            'position_controller = quad_control.position_node:main',
            'attitude_controller = quad_control.attitude_node:main',
        ],
    },
)

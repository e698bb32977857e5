"""ament_python package quad_common; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_common'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=[],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('Shared definitions of the quadrotor ESO-MPC graph: named step types, topics, '
                 'the node table, parameter specs, role interfaces and registries, records, '
                 'rotations (no ROS).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)

"""ament_python package quad_ros; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_ros'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    # the Fast DDS profile is read from its file path (FASTRTPS_DEFAULT_PROFILES_FILE)
    package_data={package_name: ['config/*.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common'],
    extras_require={'test': ['pytest']},
    zip_safe=False,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('ROS 2 glue of the quadrotor ESO-MPC graph: the lockstep node, node main, '
                 'parameter declaration, QoS and direct CDR codecs.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [

        ],
    },
)

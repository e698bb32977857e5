"""ament_python package quad_batch; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_batch'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common', 'quad_sim', 'quad_wind', 'quad_control', 'quad_kernels'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=('Batched closed loop: B cases at once as numpy arrays, step for step the '
                 "scalar loop's."),
    license='Apache-2.0',
)

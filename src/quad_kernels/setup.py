"""ament_python package quad_kernels; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_kernels'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common', 'numba>=0.68.1,<0.69'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=("Compiled (numba) loops over quad_batch's cases, bit for bit its numpy "
                 'paths.'),
    license='Apache-2.0',
)

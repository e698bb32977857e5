"""ament_python package quad_analysis; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'quad_analysis'

setup(
    name=package_name,
    version='0.2.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['quad_common', 'quad_recording'],
    extras_require={'test': ['pytest'], 'study': ['pandas>=2.1', 'pyarrow>=15']},
    zip_safe=True,
    maintainer='quad-eso-mpc maintainers',
    maintainer_email='maintainers@quad-eso-mpc.invalid',
    description=("Offline analysis: metrics, the paper's figures, quad-analyze, the study table "
                 'and report.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'quad-analyze = quad_analysis.analyze:main',
        ],
    },
)

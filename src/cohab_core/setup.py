"""Install cohab_core."""

from setuptools import find_packages, setup

PKG = 'cohab_core'

setup(
    name=PKG,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PKG}']),
        (f'share/{PKG}', ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='cohab maintainers',
    maintainer_email='cohab-maintainers@example.com',
    description='ROS-free model core of cohab: PDDL model, tasks, scenarios, profiles, errors.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'scenario = cohab_core.scenario_cli:main',
        ],
    },
)

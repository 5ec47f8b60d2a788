"""Install cohab_planner."""

from setuptools import find_packages, setup

PKG = 'cohab_planner'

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
    description=(
        'Integer-programming robot planner over resource profiles: compromise, '
        'opportunism, negotiation (sections 2.3-3).'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'plan = cohab_planner.cli:main',
            'planner_node = cohab_planner.planner_node:main',
        ],
    },
)

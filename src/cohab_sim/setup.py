"""Install cohab_sim."""

from setuptools import find_packages, setup

PKG = 'cohab_sim'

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
    description='Closed-loop simulation: the true world and its step clock, simulated humans.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'world_node = cohab_sim.world_node:main',
            'human_sim = cohab_sim.human_sim:main',
        ],
    },
)

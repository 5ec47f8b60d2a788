"""Install cohab_viz."""

from setuptools import find_packages, setup

PKG = 'cohab_viz'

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
    description='See it: the map, agents, resources and plans as RViz2/Foxglove markers.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'viz_node = cohab_viz.viz_node:main',
        ],
    },
)

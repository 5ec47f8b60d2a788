"""Install cohab_bringup: tools, launch/, config/ and the nested bags/ tree."""

import os

from setuptools import find_packages, setup

PKG = 'cohab_bringup'
DATA_DIRS = ('launch', 'config', 'bags')


def tree(folder: str) -> list[tuple[str, list[str]]]:
    """Return data_files pairs installing every file under folder to share/PKG/folder."""
    pairs = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        paths = sorted(os.path.join(root, f) for f in files)
        if paths:
            pairs.append((os.path.join('share', PKG, root), paths))
    return pairs


setup(
    name=PKG,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PKG}']),
        (f'share/{PKG}', ['package.xml']),
        *[pair for d in DATA_DIRS for pair in tree(d)],
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='cohab maintainers',
    maintainer_email='cohab-maintainers@example.com',
    description=(
        'Launch files, configuration, bags and tools (graph, sim, replay, record, '
        'lifecycle_manager) of the '
        'cohab node graph.'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'graph = cohab_bringup.graph:main',
            'replay = cohab_bringup.replay:main',
            'record = cohab_bringup.record:main',
            'sim = cohab_bringup.sim:main',
            'lifecycle_manager = cohab_bringup.lifecycle_manager:main',
        ],
    },
)

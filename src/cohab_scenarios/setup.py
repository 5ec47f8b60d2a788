"""Install cohab_scenarios: the bundled scenarios under share/cohab_scenarios/scenarios/."""

import os

from setuptools import setup

PKG = 'cohab_scenarios'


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
    packages=[],
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/packages/{PKG}']),
        # Marks PKG as holding scenarios in share/PKG/scenarios/<name>/ (empty marker):
        # ament_index_python.get_resources('cohab_scenarios') lists it.
        ('share/ament_index/resource_index/cohab_scenarios', [f'resource/cohab_scenarios/{PKG}']),
        (f'share/{PKG}', ['package.xml']),
        *tree('scenarios'),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='cohab maintainers',
    maintainer_email='cohab-maintainers@example.com',
    description='Bundled scenarios: USAR (section 3), usar2 (two humans), usar_gr (section 4).',
    license='Apache-2.0',
    tests_require=['pytest'],
)

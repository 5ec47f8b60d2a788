"""Install cohab_testing."""

from setuptools import find_packages, setup

PKG = 'cohab_testing'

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
    description="Helpers for the packages' tests: fixtures, loader mutations, the paper's plans.",
    license='Apache-2.0',
    tests_require=['pytest'],
)

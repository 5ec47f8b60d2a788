"""Install cohab_eval."""

from setuptools import find_packages, setup

PKG = 'cohab_eval'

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
    description="The evaluation harness of section 4: instance sets, runs, tables and figures.",
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'eval = cohab_eval.cli:main',
        ],
    },
)

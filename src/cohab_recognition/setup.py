"""Install cohab_recognition."""

from setuptools import find_packages, setup

PKG = 'cohab_recognition'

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
        'Goal recognition by plan-cost differences and predicted plans of the humans '
        '(section 2.2).'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'recognize = cohab_recognition.cli:main',
            'recognition_node = cohab_recognition.recognition_node:main',
        ],
    },
)

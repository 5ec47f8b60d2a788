"""Install cohab_belief."""

from setuptools import find_packages, setup

PKG = 'cohab_belief'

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
    description='Belief over a human agent: believed state, Ψ and the belief node (section 2.1).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'belief = cohab_belief.cli:main',
            'belief_node = cohab_belief.belief_node:main',
        ],
    },
)

"""Install cohab_executive."""

from setuptools import find_packages, setup

PKG = 'cohab_executive'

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
    description='The robot executes its plan: one ROS 2 action goal per plan step.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'plan_executive = cohab_executive.plan_executive_node:main',
            'pose_server = cohab_executive.pose_server_node:main',
        ],
    },
)

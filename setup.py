# Copyright 2026 The giwc_planner Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Install giwc_planner as an ament_python package (colcon) or with pip."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'giwc_planner'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/config/scenarios', glob('config/scenarios/*')),
        ('share/' + PACKAGE + '/msg_defs', glob('msg_defs/*')),
        ('share/' + PACKAGE + '/launch', glob('launch/*')),
    ],
    install_requires=[
        'setuptools',
        'numpy>=1.24',
        'scipy>=1.10',
        'PyYAML>=6.0',
        'matplotlib>=3.6',
        'casadi>=3.6.5',
        'pycddlib>=3.0.0',
        'python-flint>=0.6',
        'mcap>=1.2',
        'mcap-ros2-support>=0.5',
    ],
    zip_safe=True,
    maintainer='The giwc_planner Authors',
    maintainer_email='maintainers@giwc-planner.invalid',
    description='GIWC-based CoM trajectory planner for multi-contact humanoid locomotion.',
    license='Apache-2.0',
    extras_require={'test': ['pytest', 'hypothesis', 'psutil', 'rosbags']},
    entry_points={
        'console_scripts': [
            'planner_node = giwc_planner.ros.planner_node:main',
            'giwc-plan = giwc_planner.tools.cli:main',
            'giwc-publish = giwc_planner.ros.publish:main',
            'giwc-bench = giwc_planner.tools.benchmark:main',
            'giwc-bag-repair = giwc_planner.recording.bag_repair:main',
            'giwc-sim = giwc_planner.tools.sim:main',
        ],
    },
)

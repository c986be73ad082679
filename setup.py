# Copyright 2026 iscm_ros developers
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

"""Packaging for iscm_ros (ament_python), modelled on ros2/demos demo_nodes_py."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'iscm_ros'


def _files(pattern):
    """Return the regular files matching ``pattern``, sorted (may be empty)."""
    return sorted(path for path in glob(pattern) if os.path.isfile(path))


data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
for target, patterns in (
    ('config', ('config/*.yaml', 'config/*.csv')),
    ('launch', ('launch/*.launch.py',)),
):
    matches = sorted(path for pattern in patterns for path in _files(pattern))
    if matches:
        data_files.append((os.path.join('share', package_name, target), matches))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=[package_name, package_name + '.*']),
    # floor.c: the C reference publisher iscm-bench compiles at bench time.
    package_data={package_name: ['py.typed', 'tools/bench/floor.c']},
    data_files=data_files,
    # The same dependencies as package.xml (test/lint/test_package_dependencies.py).
    install_requires=['setuptools', 'matplotlib', 'mcap', 'mcap-ros2-support', 'numpy', 'pillow',
                      'pyyaml', 'scipy'],
    extras_require={
        'test': ['catkin_pkg', 'hypothesis', 'lxml', 'packaging', 'pytest', 'pytest-xdist',
                 'rosbags', 'yourdfpy'],
    },
    zip_safe=True,
    maintainer='iscm_ros developers',
    maintainer_email='iscm-ros@users.noreply.github.com',
    keywords=['ROS'],
    classifiers=[
        'Intended Audience :: Developers',
        'License :: OSI Approved :: Apache Software License',
        'Programming Language :: Python',
        'Topic :: Software Development',
    ],
    description='ROS 2 node and tools for the inverted slider-crank mechanism.',
    license='Apache-2.0',
    tests_require=['pytest'],
    # Each runs its module's main() behind the shutdown path (iscm_ros/entry_points.py).
    entry_points={
        'console_scripts': [
            'iscm_node = iscm_ros.entry_points:iscm_node',
            'macpherson_node = iscm_ros.entry_points:macpherson_node',
            'iscm-sweep = iscm_ros.entry_points:iscm_sweep',
            'iscm-bench = iscm_ros.entry_points:iscm_bench',
            'iscm-monitor = iscm_ros.entry_points:iscm_monitor',
            'iscm-urdf = iscm_ros.entry_points:iscm_urdf',
            'macpherson-urdf = iscm_ros.entry_points:macpherson_urdf',
            'iscm-suspension = iscm_ros.entry_points:iscm_suspension',
            'iscm-replay = iscm_ros.entry_points:iscm_replay',
            'iscm-record = iscm_ros.entry_points:iscm_record',
            'iscm-ride = iscm_ros.entry_points:iscm_ride',
            'iscm-skyhook = iscm_ros.entry_points:iscm_skyhook',
            'iscm-ride-tradeoff = iscm_ros.entry_points:iscm_ride_tradeoff',
        ],
    },
)

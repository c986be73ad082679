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

"""
Launch macpherson_node (one MacPherson corner on a shaker rig), in an optional namespace.

The common arguments (:mod:`iscm_ros.launch_args`): ``namespace``, ``params_file``
(default config/macpherson.yaml), ``use_sim_time``, ``managed``, ``autostart``,
``log_level``.  ``managed:=true`` starts it as a managed (lifecycle) node and brings it to
active; with ``autostart:=false`` as well it stays unconfigured, for a lifecycle manager
(or ``ros2 lifecycle set /macpherson_node configure``, then ``activate``) to bring it up.
A refused configure leaves it unconfigured, with the reason in its log and /diagnostics.
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.launch_args import declare_common_arguments, namespaced, node_actions
from launch import LaunchDescription


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'macpherson.yaml')
    return LaunchDescription(
        declare_common_arguments(default_params, 'ROS 2 parameter file for macpherson_node')
        + [namespaced(*node_actions('macpherson_node', 'macpherson_node',
                                    emulate_tty=True))])

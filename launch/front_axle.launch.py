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
Launch the front axle: macpherson_node in front_left and front_right, from one file.

The common arguments (:mod:`iscm_ros.launch_args`): ``namespace`` (in front of both
corners: ``car`` gives /car/front_left and /car/front_right), ``params_file`` (default
config/front_axle.yaml, a section per corner, the right one mirrored: y -> -y),
``use_sim_time``, ``managed``, ``autostart``, ``log_level``.  ``managed:=true`` starts both
corners as managed (lifecycle) nodes and brings each to active; ``autostart:=false`` as
well leaves them unconfigured for a lifecycle manager, or for ``ros2 lifecycle set
/front_left/macpherson_node configure`` (then ``activate``, and the same for
``/front_right/macpherson_node``).
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.launch_args import corner_nodes, declare_common_arguments
from launch import LaunchDescription

#: The namespaces, one per corner; config/front_axle.yaml has a section for each.
CORNERS = ('front_left', 'front_right')


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'front_axle.yaml')
    return LaunchDescription(
        declare_common_arguments(default_params, 'one parameter file with a section per '
                                 'corner (the right one mirrored: y -> -y)')
        + [corner_nodes('macpherson_node', 'macpherson_node', CORNERS)])

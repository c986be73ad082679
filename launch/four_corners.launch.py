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
Launch four namespaced iscm_node instances, one per corner of a car.

The common arguments (:mod:`iscm_ros.launch_args`): ``namespace`` (in front of the
corners: ``car`` gives /car/front_left ...), ``params_file`` (default
config/four_corners.yaml, a section per corner), ``use_sim_time``, ``managed``,
``autostart``, ``log_level``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.launch_args import corner_nodes, declare_common_arguments
from launch import LaunchDescription

CORNERS = ('front_left', 'front_right', 'rear_left', 'rear_right')


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'four_corners.yaml')
    return LaunchDescription(
        declare_common_arguments(default_params,
                                 'one parameter file with a section per corner')
        + [corner_nodes('iscm_node', 'iscm_node', CORNERS)])

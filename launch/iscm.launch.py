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
Launch iscm_node with a parameter file, in an optional namespace.

The common arguments (:mod:`iscm_ros.launch_args`): ``namespace``, ``params_file``
(default config/iscm.yaml), ``use_sim_time``, ``managed`` (a managed node, brought to
active unless ``autostart:=false``), ``autostart``, ``log_level``; and
``robot_state_publisher:=true`` to start robot_state_publisher with the URDF generated
from ``params_file``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.launch_args import declare_common_arguments, namespaced, node_actions
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import Command, LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackagePrefix


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'iscm.yaml')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    urdf_tool = PathJoinSubstitution(
        [FindPackagePrefix('iscm_ros'), 'lib', 'iscm_ros', 'iscm-urdf'])
    return LaunchDescription(declare_common_arguments(
        default_params, 'ROS 2 parameter file for iscm_node') + [
        DeclareLaunchArgument('robot_state_publisher', default_value='false',
                              description='also start robot_state_publisher with the '
                                          'URDF generated from params_file'),
        namespaced(*node_actions('iscm_node', 'iscm_node', emulate_tty=True)),
        Node(
            package='robot_state_publisher',
            executable='robot_state_publisher',
            namespace=namespace,
            parameters=[{
                'robot_description': ParameterValue(
                    # The node's own section of params_file: the URDF matches its geometry.
                    Command([urdf_tool, ' --params-file ', params_file,
                             ' --namespace /', namespace]), value_type=str),
                'use_sim_time': LaunchConfiguration('use_sim_time'),
            }],
            condition=IfCondition(LaunchConfiguration('robot_state_publisher')),
        ),
    ])

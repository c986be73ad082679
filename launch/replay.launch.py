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
Launch the replay demo: macpherson_node following a recorded damper potentiometer.

macpherson_node (``params_file``, default config/macpherson.yaml) runs with
``drive.mode:=joint_state`` on its strut joint; ``iscm-replay`` plays ``recording``
(default config/macpherson_damper_bump.csv: the strut length through a bump and a
rebound, 2 s at 200 Hz; or an MCAP file's strut_length channel) into its
``drive_joint_states``, ``rate_scale`` times as fast, over and over unless ``loop:=false``.
Both run in ``namespace``; the other common arguments (:mod:`iscm_ros.launch_args`:
``use_sim_time``, ``managed``, ``autostart``, ``log_level``) apply to the node.  A replay
should lose no row, so the node's drive subscription is made reliable with room for a
second of rows (:func:`iscm_ros.tools.replay.lossless_drive_overrides`).
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.interface import MACPHERSON_JOINT_NAMES, STRUT_INDEX
from iscm_ros.launch_args import declare_common_arguments, namespaced, node_actions
from iscm_ros.tools.replay import lossless_drive_overrides
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

STRUT_JOINT = MACPHERSON_JOINT_NAMES[STRUT_INDEX]


def _corner_node(context):
    # The QoS overrides are named by the topic resolved in the namespace: known at launch.
    namespace = LaunchConfiguration('namespace').perform(context)
    drive = {'drive.mode': 'joint_state', 'drive.joint': STRUT_JOINT,
             **lossless_drive_overrides(namespace)}
    return [namespaced(*node_actions('macpherson_node', 'macpherson_node',
                                     parameters=[drive], emulate_tty=True))]


def generate_launch_description():
    config = os.path.join(get_package_share_directory('iscm_ros'), 'config')
    loop = LaunchConfiguration('loop')
    replay_arguments = [LaunchConfiguration('recording'), '--joint', STRUT_JOINT,
                        '--rate-scale', LaunchConfiguration('rate_scale')]
    replay_options = {'package': 'iscm_ros', 'executable': 'iscm-replay',
                      'name': 'iscm_replay', 'output': 'screen',
                      'ros_arguments': ['--log-level', LaunchConfiguration('log_level')]}
    return LaunchDescription(declare_common_arguments(
        os.path.join(config, 'macpherson.yaml'), 'ROS 2 parameter file for macpherson_node') + [
        DeclareLaunchArgument('recording',
                              default_value=os.path.join(config,
                                                         'macpherson_damper_bump.csv'),
                              description='CSV time,strut_length [s, m] (or an MCAP file) '
                                          'to replay'),
        DeclareLaunchArgument('rate_scale', default_value='1.0',
                              description='play the recording this many times as fast'),
        DeclareLaunchArgument('loop', default_value='true',
                              description='repeat the recording until Ctrl-C'),
        OpaqueFunction(function=_corner_node),
        namespaced(
            Node(arguments=replay_arguments + ['--loop'], condition=IfCondition(loop),
                 **replay_options),
            Node(arguments=replay_arguments, condition=UnlessCondition(loop),
                 **replay_options)),
    ])

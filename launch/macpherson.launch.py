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

``managed:=true`` starts it as a managed (lifecycle) node (``-p managed:=true``) and
brings it to active: configure at start, activate once it is inactive.  With
``autostart:=false`` as well it stays unconfigured, for a lifecycle manager (or
``ros2 lifecycle set /macpherson_node configure``, then ``activate``) to bring it up.  A
refused configure leaves it unconfigured, with the reason in its log and /diagnostics.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.conditions import IfCondition, UnlessCondition
from launch.events import matches_action
from launch.substitutions import AndSubstitution, LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'macpherson.yaml')
    params_file = LaunchConfiguration('params_file')
    use_sim_time = LaunchConfiguration('use_sim_time')
    managed = LaunchConfiguration('managed')
    autostart = IfCondition(AndSubstitution(managed, LaunchConfiguration('autostart')))
    node_options = {'package': 'iscm_ros', 'executable': 'macpherson_node',
                    'name': 'macpherson_node', 'namespace': LaunchConfiguration('namespace'),
                    'output': 'screen', 'emulate_tty': True}
    managed_node = LifecycleNode(
        parameters=[params_file, {'use_sim_time': use_sim_time, 'managed': True}],
        condition=IfCondition(managed), **node_options)

    def change_state(transition_id, **kwargs):
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(managed_node),
                                           transition_id=transition_id), **kwargs)

    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameter file for macpherson_node'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node and its topics'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='follow /clock instead of the wall clock'),
        DeclareLaunchArgument('managed', default_value='false',
                              description='start macpherson_node as a managed (lifecycle) '
                                          'node'),
        DeclareLaunchArgument('autostart', default_value='true',
                              description='with managed:=true: bring it to active; false '
                                          'leaves it unconfigured for a lifecycle manager'),
        Node(parameters=[params_file, {'use_sim_time': use_sim_time}],
             condition=UnlessCondition(managed), **node_options),
        managed_node,
        RegisterEventHandler(OnStateTransition(
            target_lifecycle_node=managed_node, start_state='configuring',
            goal_state='inactive',
            entities=[change_state(Transition.TRANSITION_ACTIVATE)]),
            condition=autostart),
        change_state(Transition.TRANSITION_CONFIGURE, condition=autostart),
    ])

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

``managed:=true`` starts both corners as managed (lifecycle) nodes and brings each to
active (configure at start, activate once it is inactive); ``autostart:=false`` as well
leaves them unconfigured for a lifecycle manager, or for ``ros2 lifecycle set
/front_left/macpherson_node configure`` (then ``activate``, and the same for
``/front_right/macpherson_node``).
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

#: The namespaces, one per corner; config/front_axle.yaml has a section for each.
CORNERS = ('front_left', 'front_right')


def _corner(namespace, params_file, use_sim_time, managed, autostart):
    """Return the actions of one corner: its node, plain or managed, and the start."""
    options = {'package': 'iscm_ros', 'executable': 'macpherson_node',
               'name': 'macpherson_node', 'namespace': namespace, 'output': 'screen'}
    managed_node = LifecycleNode(
        parameters=[params_file, {'use_sim_time': use_sim_time, 'managed': True}],
        condition=IfCondition(managed), **options)

    def change_state(transition_id, **kwargs):
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(managed_node),
                                           transition_id=transition_id), **kwargs)

    return [
        Node(parameters=[params_file, {'use_sim_time': use_sim_time}],
             condition=UnlessCondition(managed), **options),
        managed_node,
        RegisterEventHandler(OnStateTransition(
            target_lifecycle_node=managed_node, start_state='configuring',
            goal_state='inactive',
            entities=[change_state(Transition.TRANSITION_ACTIVATE)]),
            condition=autostart),
        change_state(Transition.TRANSITION_CONFIGURE, condition=autostart),
    ]


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'front_axle.yaml')
    params_file = LaunchConfiguration('params_file')
    use_sim_time = LaunchConfiguration('use_sim_time')
    managed = LaunchConfiguration('managed')
    autostart = IfCondition(AndSubstitution(managed, LaunchConfiguration('autostart')))
    return LaunchDescription(
        [DeclareLaunchArgument('params_file', default_value=default_params,
                               description='one parameter file with a section per corner '
                                           '(the right one mirrored: y -> -y)'),
         DeclareLaunchArgument('use_sim_time', default_value='false',
                               description='follow /clock instead of the wall clock'),
         DeclareLaunchArgument('managed', default_value='false',
                               description='start both corners as managed (lifecycle) nodes'),
         DeclareLaunchArgument('autostart', default_value='true',
                               description='with managed:=true: bring them to active; false '
                                           'leaves them unconfigured for a lifecycle manager')]
        + [action for corner in CORNERS
           for action in _corner(corner, params_file, use_sim_time, managed, autostart)])

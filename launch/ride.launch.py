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
Launch macpherson_node as a live ride plant (``drive.mode: road``) and a controller.

``ros2 launch iscm_ros ride.launch.py controller:=skyhook|none road:=PROFILE`` starts the
plant on ``params_file`` (default ``config/quarter_car_iso.yaml``) with ``road.profile``
set to ``road`` (empty: the file's; ``topic``: from ``road_height_command``) and, with
``controller:=skyhook``, ``iscm-skyhook`` (``gain``, ``semi_active``) in the same
namespace, closing the loop over ``body_velocity``/``strut_velocity`` ->
``strut_force_command``.  ``ride_semi_active:=true`` makes the plant itself refuse what a
damper cannot give.  The common arguments (:mod:`iscm_ros.launch_args`): ``namespace``,
``params_file``, ``use_sim_time``, ``managed``, ``autostart`` (the plant; the controller is
a plain node), ``log_level``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from iscm_ros.launch_args import declare_common_arguments, namespaced, node_actions
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

CONTROLLERS = ('skyhook', 'none')
#: This file's own arguments (name, default, description), after the common ones.
RIDE_ARGUMENTS = (
    ('controller', 'skyhook', 'skyhook or none (passive)'),
    ('road', '', 'road.profile (flat, step, bump, sine, iso8608, csv, topic); '
                 "empty: the file's"),
    ('gain', '2000.0', 'skyhook gain [N s/m]'),
    ('semi_active', 'false', 'skyhook: only what a damper could give'),
    ('ride_semi_active', 'false', 'the plant: apply only what a damper could give'),
    ('publish_rate', '1000.0', "the plant's publish rate [Hz] (>= 1 / ride.step)"),
)


def _nodes(context):
    value = {name: LaunchConfiguration(name).perform(context) for name in (
        'use_sim_time', 'controller', 'road', 'gain', 'semi_active', 'ride_semi_active',
        'publish_rate')}
    if value['controller'] not in CONTROLLERS:
        raise RuntimeError(f"controller = {value['controller']!r}: must be one of "
                           + ', '.join(CONTROLLERS))
    true = {'true': True, 'false': False}
    overrides = {'drive.mode': 'road', 'ride.semi_active': true[value['ride_semi_active']],
                 'publish_rate': float(value['publish_rate'])}
    if value['road']:
        overrides['road.profile'] = value['road']
    actions = node_actions('macpherson_node', 'macpherson_node', parameters=[overrides],
                           emulate_tty=True)
    if value['controller'] == 'skyhook':
        actions.append(Node(
            package='iscm_ros', executable='iscm-skyhook', name='iscm_skyhook',
            output='screen', emulate_tty=True,
            ros_arguments=['--log-level', LaunchConfiguration('log_level')],
            parameters=[{'gain': float(value['gain']),
                         'semi_active': true[value['semi_active']],
                         'use_sim_time': true[value['use_sim_time']]}]))
    return [namespaced(*actions)]


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('iscm_ros'), 'config', 'quarter_car_iso.yaml')
    return LaunchDescription(
        declare_common_arguments(default_params, 'ROS 2 parameter file of the quarter car')
        + [DeclareLaunchArgument(name, default_value=default, description=text)
           for name, default, text in RIDE_ARGUMENTS]
        + [OpaqueFunction(function=_nodes)])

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
The arguments every launch file of the package takes, and the node start they control.

Every ``launch/*.launch.py`` declares :data:`COMMON_ARGUMENTS` through
:func:`declare_common_arguments` and starts its nodes with :func:`node_actions`, so
``namespace``, ``params_file``, ``use_sim_time``, ``managed``, ``autostart`` and
``log_level`` mean the same in each:

- ``namespace``: pushed in front of every node's own namespace (``car`` puts a corner
  ``front_left`` in ``/car/front_left``); a file with a section per corner
  (``/front_left/iscm_node``) still gives each corner its own section there
  (:func:`corner_nodes`);
- ``params_file``: the ROS 2 parameter file (each launch file names its default);
- ``use_sim_time``: follow /clock instead of the wall clock;
- ``managed``: start the nodes as managed (lifecycle) nodes (``-p managed:=true``);
- ``autostart``: with ``managed:=true``, configure each node at start and activate it once
  it is inactive; ``false`` leaves them unconfigured for a lifecycle manager or
  ``ros2 lifecycle set``.  A refused configure leaves a node unconfigured, with the reason
  in its log;
- ``log_level``: the nodes' log level (``--ros-args --log-level``).

``launch`` and ``launch_ros`` are imported inside the functions, so this module (and the
package) imports without them: they come with a ROS install, not with the pip wheels.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

#: (name, default or None for the launch file's own, description) of each common argument.
COMMON_ARGUMENTS = (
    ('namespace', '', 'namespace pushed in front of every node (and its topics)'),
    ('params_file', None, 'ROS 2 parameter file for the nodes'),
    ('use_sim_time', 'false', 'follow /clock instead of the wall clock'),
    ('managed', 'false', 'start the nodes as managed (lifecycle) nodes'),
    ('autostart', 'true', 'with managed:=true: bring them to active; false leaves them '
                          'unconfigured for a lifecycle manager'),
    ('log_level', 'info', 'log level of the nodes (debug, info, warn, error, fatal)'),
)
COMMON_ARGUMENT_NAMES = tuple(name for name, _, _ in COMMON_ARGUMENTS)


def declare_common_arguments(params_file: str, params_description: Optional[str] = None
                             ) -> list[Any]:
    """Return a DeclareLaunchArgument per common argument; ``params_file`` is the default."""
    from launch.actions import DeclareLaunchArgument

    declared = []
    for name, default, description in COMMON_ARGUMENTS:
        if name == 'params_file':
            default, description = params_file, params_description or description
        declared.append(DeclareLaunchArgument(name, default_value=default,
                                              description=description))
    return declared


def namespaced(*actions: Any) -> Any:
    """Return ``actions`` in a group under the ``namespace`` argument (scoped)."""
    from launch.actions import GroupAction
    from launch_ros.actions import PushRosNamespace
    from launch.substitutions import LaunchConfiguration

    return GroupAction([PushRosNamespace(LaunchConfiguration('namespace')), *actions])


def node_actions(executable: str, name: str, namespace: str = '',
                 parameters: Sequence[Any] = (), **options: Any) -> list[Any]:
    """
    Return the actions that start one node as the common arguments say.

    A plain ``Node`` unless ``managed``; a ``LifecycleNode`` (``managed: true``) if it is,
    configured at start and activated once inactive when ``autostart`` is true too.  The
    node gets ``params_file``, then ``parameters``, then ``use_sim_time``, and
    ``--log-level log_level``.  Put the result in :func:`namespaced` for ``namespace``.
    """
    from launch.actions import EmitEvent, RegisterEventHandler
    from launch.conditions import IfCondition, UnlessCondition
    from launch.events import matches_action
    from launch.substitutions import AndSubstitution, LaunchConfiguration
    from launch_ros.actions import LifecycleNode, Node
    from launch_ros.event_handlers import OnStateTransition
    from launch_ros.events.lifecycle import ChangeState
    from lifecycle_msgs.msg import Transition

    use_sim_time = LaunchConfiguration('use_sim_time')
    managed = LaunchConfiguration('managed')
    autostart = IfCondition(AndSubstitution(managed, LaunchConfiguration('autostart')))
    node_parameters = [LaunchConfiguration('params_file'), *parameters]
    options = {'package': 'iscm_ros', 'executable': executable, 'name': name,
               'namespace': namespace, 'output': 'screen',
               'ros_arguments': ['--log-level', LaunchConfiguration('log_level')],
               **options}
    managed_node = LifecycleNode(
        parameters=node_parameters + [{'use_sim_time': use_sim_time, 'managed': True}],
        condition=IfCondition(managed), **options)

    def change_state(transition_id: int, **kwargs: Any) -> Any:
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(managed_node),
                                           transition_id=transition_id), **kwargs)

    return [
        Node(parameters=node_parameters + [{'use_sim_time': use_sim_time}],
             condition=UnlessCondition(managed), **options),
        managed_node,
        RegisterEventHandler(OnStateTransition(
            target_lifecycle_node=managed_node, start_state='configuring',
            goal_state='inactive', entities=[change_state(Transition.TRANSITION_ACTIVATE)]),
            condition=autostart),
        change_state(Transition.TRANSITION_CONFIGURE, condition=autostart),
    ]


def corner_nodes(executable: str, name: str, corners: Sequence[str],
                 **options: Any) -> Any:
    """
    Return the action that starts one node per corner, each with its section of the file.

    At launch, ``params_file`` is read as rcl reads it for ``/<corner>/<name>`` (its
    ``/**`` sections, then the corner's own); each corner's node gets those values as well
    as the file, so under a pushed ``namespace`` (``/car/front_left/<name>``, which the
    file's ``/front_left/<name>`` section does not match) it still runs with its own.
    """
    from launch.actions import OpaqueFunction
    from launch.substitutions import LaunchConfiguration

    def build(context: Any) -> list[Any]:
        import tempfile

        from iscm_ros.parameters import load_parameter_file
        import yaml

        path = LaunchConfiguration('params_file').perform(context)
        actions = []
        for corner in corners:
            # A file of its own ('/**': the corner's values), as launch_ros writes a dict;
            # a dict would reach the node with its lists dumped as Python tuples.
            section = {key: list(value) if isinstance(value, tuple) else value
                       for key, value in load_parameter_file(
                           path, node_name=name, namespace='/' + corner).items()}
            with tempfile.NamedTemporaryFile('w', prefix=f'iscm_{corner}_', suffix='.yaml',
                                             delete=False) as stream:
                yaml.safe_dump({'/**': {'ros__parameters': section}}, stream)
            actions += node_actions(executable, name, namespace=corner,
                                    parameters=[stream.name], **options)
        return [namespaced(*actions)]

    return OpaqueFunction(function=build)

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
The node-wide parameters every node of the package declares: one table, one config part.

=================  ============  =========  ====================================  =========
name               type          default    range / rule                          read-only
=================  ============  =========  ====================================  =========
``publish_rate``   double        100.0 Hz   (0, 10000]                            no
``joint_names``    string array  the node's three distinct, non-empty names       yes
``frame_id``       string        base_link  not blank                             yes
``marker_rate``    double        10.0 Hz    [0, 10000]; 0 disables the markers    no
``executor``       string        'auto'     'auto', 'events', 'single_threaded'   yes
``managed``        bool          false      run as a lifecycle node               yes
=================  ============  =========  ====================================  =========

:func:`node_wide_parameters` returns these rows in this order, given what differs per
node (the joint names and what they are, what the marker frame is);
:class:`NodeWideConfig` holds their validated values and is the base of every node's
config, so the node skeleton (:mod:`iscm_ros.node.managed`) reads them the same way on
every node.  :func:`resolve_executor` is the one rule of ``executor: auto``.  The
``drive.*`` rows are :mod:`iscm_ros.parameters.drive`'s.  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from iscm_ros.interface import (AUTO_EXECUTOR, EVENTS_EXECUTOR, EXECUTOR_CHOICES,
                                MAX_PUBLISH_RATE, SINGLE_THREADED_EXECUTOR)
from iscm_ros.parameters.spec import not_blank, ParameterSpec, refusal

#: The node-wide parameters, in table order.
NODE_WIDE_NAMES = ('publish_rate', 'joint_names', 'frame_id', 'marker_rate', 'executor',
                   'managed')

PUBLISH_RATE = ParameterSpec(
    'publish_rate', 100.0, 'rate of state computation and publication', unit='Hz',
    minimum=0.0, maximum=MAX_PUBLISH_RATE, exclusive_minimum=True)
MARKER_RATE = ParameterSpec(
    'marker_rate', 10.0,
    'rate of mechanism_markers: every N-th tick, N = max(1, round(publish_rate / '
    'marker_rate)); 0 disables them', unit='Hz', minimum=0.0, maximum=MAX_PUBLISH_RATE)
EXECUTOR = ParameterSpec(
    'executor', AUTO_EXECUTOR, "rclpy executor: 'auto' picks 'single_threaded' when the node "
    'subscribes to an input topic in its mode or to /clock (use_sim_time; bounded under a '
    "flood), else 'events'",
    read_only=True, choices=EXECUTOR_CHOICES)
MANAGED = ParameterSpec(
    'managed', False, 'run as a managed (lifecycle) node: publish only once configured and '
    'activated through ~/change_state', read_only=True)


def resolve_executor(requested: str, has_inputs: bool) -> str:
    """
    Return the executor a node runs for its ``executor`` value ``requested``.

    ``auto`` is ``single_threaded`` for a node that subscribes to an input topic in its
    mode (``has_inputs``): a wait set holds one sample per subscription whatever the input
    rate, where the EventsExecutor queues one event per arriving message without bound
    (docs/drives.md "Flood policy"); ``events`` for a publish-only node, the cheaper one.
    Any other value is returned as it is.
    """
    if requested != AUTO_EXECUTOR:
        return requested
    return SINGLE_THREADED_EXECUTOR if has_inputs else EVENTS_EXECUTOR


def check_joint_names(name: str, value: Any) -> None:
    """Refuse anything but three distinct, non-empty names ROS strings can hold."""
    names = list(value)
    if len(names) != 3:
        raise refusal(name, names, 'must name exactly 3 joints (crank, slider, coupler), '
                      f'got {len(names)}')
    if any(not joint.strip() for joint in names):
        raise refusal(name, names, 'joint names must not be empty')
    if any('\0' in joint for joint in names):
        raise refusal(name, names, 'a ROS string cannot hold a NUL character')
    try:
        for joint in names:
            joint.encode('utf-8')
    except UnicodeEncodeError:
        raise refusal(name, names, 'joint names must be valid UTF-8 text '
                      '(no lone surrogates)') from None
    if len(set(names)) != 3:
        raise refusal(name, names, 'joint names must be distinct')


def node_wide_parameters(joint_names: Sequence[str], joint_names_summary: str,
                         frame_summary: str) -> tuple[ParameterSpec, ...]:
    """
    Return a node's node-wide specs, in the order of :data:`NODE_WIDE_NAMES`.

    ``joint_names`` the default JointState names, ``joint_names_summary`` what each one
    is, ``frame_summary`` what the markers' frame is.
    """
    return (
        PUBLISH_RATE,
        ParameterSpec('joint_names', list(joint_names), joint_names_summary, read_only=True,
                      validator=check_joint_names),
        ParameterSpec('frame_id', 'base_link', frame_summary, read_only=True,
                      validator=not_blank),
        MARKER_RATE,
        EXECUTOR,
        MANAGED,
    )


@dataclass(frozen=True)
class NodeWideConfig:
    """The validated node-wide parameters: the first fields of every node's config."""

    publish_rate: float
    joint_names: tuple[str, str, str]
    frame_id: str
    marker_rate: float
    executor: str
    managed: bool

    @property
    def marker_divider(self) -> int:
        """Publish markers every this many ticks; 0 when they are disabled."""
        if self.marker_rate == 0.0:
            return 0
        return max(1, round(self.publish_rate / self.marker_rate))


def node_wide_values(merged: Mapping[str, Any]) -> dict[str, Any]:
    """Return the :class:`NodeWideConfig` fields of a checked parameter set, by name."""
    values = {name: merged[name] for name in NODE_WIDE_NAMES}
    values['joint_names'] = tuple(values['joint_names'])
    return values

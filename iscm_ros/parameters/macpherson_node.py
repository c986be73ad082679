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
The parameters of macpherson_node: the table, :class:`MacPhersonConfig`, :func:`build_config`.

One table (:data:`PARAMETERS`) gives the node its ParameterDescriptors and docs/parameters.md its
rows: the corner's rows and rules (hardpoints, travel range, shaker inside it, the
``drive.*`` rows of the shaker and the ``joint_state`` drive) are
:mod:`iscm_ros.parameters.corner`'s, the node-wide ones (rates, frame, executor,
``managed``) :mod:`iscm_ros.parameters.node_wide`'s, the ``drive.mode: road`` ones (the
ride table, ``ride.*``) :mod:`iscm_ros.parameters.ride_node`'s.  In ``joint_state`` mode
``drive.joint`` must be the lower-arm joint (forward solve) or the strut joint (inverse
solve) of ``joint_names``.  The defaults are the compact car front corner of
``config/macpherson.yaml`` (a test keeps the two equal).  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Optional

from iscm_ros.interface import (LOWER_ARM_INDEX, MACPHERSON_JOINT_NAMES, MACPHERSON_NODE_NAME,
                                STRUT_INDEX)
from iscm_ros.parameters.corner import (CORNER_DRIVE_PARAMETERS, corner_from_checked,
                                        DEFAULT_HARDPOINTS, HARDPOINT_PARAMETERS,
                                        ShakerDrive, TRAVEL_PARAMETERS)
from iscm_ros.parameters.drive import (corner_joint_role, DRIVE_LIMIT_PARAMETERS, FOLLOW_MODE,
                                       JointDrive, ROAD_MODE)
from iscm_ros.parameters.node_wide import (node_wide_parameters, node_wide_values,
                                           NodeWideConfig)
from iscm_ros.parameters.ride_node import build_road_mode, RIDE_NODE_PARAMETERS, RoadMode
from iscm_ros.parameters.spec import (check_values, ConfigError, NodeTable, ParameterSpec,
                                      plain)
from iscm_ros.suspension.corner import MacPhersonCorner
from iscm_ros.suspension.hardpoints import SuspensionError

__all__ = [
    'build_config', 'DEFAULT_HARDPOINTS', 'JointDrive', 'MacPhersonConfig', 'PARAMETERS', 'SPECS',
    'TABLE', 'unknown_parameter_warnings',
]

PARAMETERS: tuple[ParameterSpec, ...] = (
    HARDPOINT_PARAMETERS + TRAVEL_PARAMETERS + CORNER_DRIVE_PARAMETERS + node_wide_parameters(
        MACPHERSON_JOINT_NAMES,
        'JointState names of the lower arm (lower_arm_angle), strut top (strut rotation '
        'from design) and strut (strut_length) joints',
        'frame of the markers: the vehicle frame, ISO 8855, origin on the ground under the '
        'centreline')) + RIDE_NODE_PARAMETERS


@dataclass(frozen=True)
class MacPhersonConfig(NodeWideConfig):
    """A complete, validated parameter set of macpherson_node (node-wide fields first)."""

    corner: MacPhersonCorner
    drive: ShakerDrive
    """The shaker (``drive.offset``, ``drive.amplitude``, ``drive.frequency``)."""
    joint_drive: JointDrive
    road: Optional[RoadMode] = None
    """drive.mode road: the quarter car and its inputs (:mod:`.ride_node`); else None."""


def build_config(values: Mapping[str, Any]) -> MacPhersonConfig:
    """
    Validate a full parameter set (missing names take their defaults).

    Raises :class:`ConfigError` for the first invalid value, then for a corner
    :func:`~iscm_ros.parameters.corner.corner_from_checked` refuses, then, in
    ``joint_state`` mode, for a ``drive.joint`` that is neither the lower-arm nor the
    strut joint, in ``road`` mode for a ride set
    :func:`~iscm_ros.parameters.ride_node.build_road_mode` refuses (one line each).
    """
    merged = check_values(SPECS, {name: plain(value) for name, value in values.items()})
    try:
        corner = corner_from_checked(merged)
    except SuspensionError as error:
        raise ConfigError(str(error)) from None
    node_wide = node_wide_values(merged)
    joint_names = node_wide['joint_names']
    mode, joint = merged['drive.mode'], merged['drive.joint']
    role = None if mode != FOLLOW_MODE else corner_joint_role(
        joint, joint_names[LOWER_ARM_INDEX], joint_names[STRUT_INDEX])
    return MacPhersonConfig(
        corner=corner.corner, drive=corner.drive,
        joint_drive=JointDrive(mode, joint, role,
                               *(merged[name] for name in DRIVE_LIMIT_PARAMETERS)),
        road=build_road_mode(merged, node_wide['publish_rate'], corner.corner)
        if mode == ROAD_MODE else None,
        **node_wide)


#: macpherson_node's parameters, for the node skeleton.
TABLE = NodeTable(MACPHERSON_NODE_NAME, PARAMETERS, build_config)
SPECS: dict[str, ParameterSpec] = TABLE.specs


def unknown_parameter_warnings(names: Iterable[Any]) -> list[str]:
    """One warning per name that is not a parameter of macpherson_node."""
    return TABLE.unknown_parameter_warnings(names)

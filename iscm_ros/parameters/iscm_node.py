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
The parameters of iscm_node: the table, :class:`NodeConfig` and :func:`build_config`.

One table (:data:`PARAMETERS`) serves the node (its ParameterDescriptors),
the sweep tool and the docs, so they can never disagree; its rules come from
the kinematics (link lengths, branches) and the ROS contract (rates, executors).

Typing rule (as ROS 2 itself applies it): a double parameter takes a YAML
float only; ``publish_rate: 50`` must be written ``50.0``.

The ``drive.*`` rows are :data:`iscm_ros.parameters.drive.ISCM_DRIVE_PARAMETERS`
(docs/drives.md); :class:`DriveConfig` holds them, and in ``joint_state`` mode the role of
``drive.joint`` among ``joint_names`` (crank: forward solve, coupler: inverse solve).
``qos_overrides.*`` names are rclpy's (``QoSOverridingOptions``), not in the table.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from iscm_ros.interface import COUPLER_INDEX, CRANK_INDEX, DEFAULT_JOINT_NAMES, NODE_NAME
from iscm_ros.kinematics.geometry import (ASSEMBLY_BRANCHES, check_length, check_slider_offset,
                                          Geometry, GeometryError, MAX_LENGTH, MIN_LENGTH,
                                          MIN_SLIDER_OFFSET)
from iscm_ros.parameters import spec as machinery
from iscm_ros.parameters.drive import (drive_joint_role, DRIVE_PREFIX, FOLLOW_MODE,
                                       ISCM_DRIVE_PARAMETERS, JointDrive)
from iscm_ros.parameters.node_wide import (node_wide_parameters, node_wide_values,
                                           NodeWideConfig)
from iscm_ros.parameters.spec import ConfigError, NodeTable, ParameterSpec

MAX_CRANK_VELOCITY = 10000.0
MAX_CRANK_ACCELERATION = 1.0e6
#: What the geometry's checks of L1, L2 and L4 enforce, in words.
LENGTH_RULE = f'within [{MIN_LENGTH!r}, {MAX_LENGTH!r}] m'
SLIDER_OFFSET_RULE = f'within [{MIN_SLIDER_OFFSET!r}, {MAX_LENGTH!r}] m'


def _check_slider_offset(name: str, value: Any) -> None:
    check_slider_offset(value, name)


PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('ground_length', 0.030,
                  'L1: distance O->C between crank pivot and slider pivot', unit='m',
                  validator=check_length, rule=LENGTH_RULE),
    ParameterSpec('crank_length', 0.010, 'L2: crank O->A', unit='m',
                  validator=check_length, rule=LENGTH_RULE),
    ParameterSpec('slider_offset', 0.005,
                  'L4: slider arm C->B, offset of the coupler line from C; '
                  'slider_offset < |ground_length - crank_length|', unit='m',
                  validator=_check_slider_offset, rule=SLIDER_OFFSET_RULE),
    ParameterSpec('assembly_branch', 'positive',
                  "assembly, the +/- root of paper Eq. 12: 'positive' (paper's, "
                  "theta3 = theta4 + 90 deg) or 'negative' (mirrored)", read_only=True,
                  choices=ASSEMBLY_BRANCHES),
    ParameterSpec('initial_crank_angle', 0.0, 'theta2(t0): crank angle at start', unit='rad',
                  read_only=True),
    ParameterSpec('crank_velocity', 15.0, 'omega2: crank angular velocity at t0',
                  unit='rad/s', minimum=-MAX_CRANK_VELOCITY, maximum=MAX_CRANK_VELOCITY),
    ParameterSpec('crank_acceleration', 0.0, 'alpha2: constant crank angular acceleration',
                  unit='rad/s^2', minimum=-MAX_CRANK_ACCELERATION,
                  maximum=MAX_CRANK_ACCELERATION),
) + node_wide_parameters(
    DEFAULT_JOINT_NAMES,
    'JointState names of the crank (theta2), slider (theta4) and coupler (L3) joints',
    'frame of the markers (ground O at its origin)',
) + ISCM_DRIVE_PARAMETERS

SPECS: dict[str, ParameterSpec] = machinery.index(PARAMETERS)
GEOMETRY_PARAMETERS = ('ground_length', 'crank_length', 'slider_offset', 'assembly_branch')
#: Parameters the ROS client library owns; accepted in files, not ours to check.
ROS_PARAMETERS = tuple(spec.name for spec in machinery.RCLPY_PARAMETERS)
#: The crank's own parameters (the rest are node-wide, drive.* or the geometry).
CRANK_PARAMETERS = ('initial_crank_angle', 'crank_velocity', 'crank_acceleration')


@dataclass(frozen=True)
class DriveConfig(JointDrive):
    """
    What moves the crank: the validated ``drive.*`` parameters (docs/drives.md).

    ``mode`` 'clock', 'oscillate' or 'joint_state'; ``role`` in joint_state mode 'crank'
    (forward solve) or 'coupler' (inverse), None otherwise.
    """

    crank_side: str
    offset: float
    amplitude: float
    frequency: float


@dataclass(frozen=True)
class NodeConfig(NodeWideConfig):
    """A complete, validated parameter set of iscm_node (node-wide fields first)."""

    geometry: Geometry
    initial_crank_angle: float
    crank_velocity: float
    crank_acceleration: float
    drive: DriveConfig

    @property
    def joint_drive(self) -> DriveConfig:
        """Return the joint_state drive's parameters (every node config has them)."""
        return self.drive


def check_value(name: str, value: Any) -> None:
    """Raise :class:`ConfigError` unless ``value`` is valid for ``name`` on its own."""
    SPECS[name].check(value)


def build_config(values: Mapping[str, Any]) -> NodeConfig:
    """
    Validate a full parameter set (missing names take their defaults).

    Raises :class:`ConfigError` for the first invalid value, then for a
    geometry that cannot turn the crank fully (see
    :func:`iscm_ros.kinematics.geometry.validate_geometry`), then, in
    ``joint_state`` mode, for a ``drive.joint`` that is neither the crank nor
    the coupler joint.
    """
    merged = machinery.check_values(SPECS, values)
    try:
        geometry = Geometry(*(merged[name] for name in GEOMETRY_PARAMETERS))
    except GeometryError as error:
        raise ConfigError(str(error)) from None
    node_wide = node_wide_values(merged)
    joint_names = node_wide['joint_names']
    drive = {name[len(DRIVE_PREFIX):]: value for name, value in merged.items()
             if name.startswith(DRIVE_PREFIX)}
    role = None
    if drive['mode'] == FOLLOW_MODE:
        role = drive_joint_role(drive['joint'], joint_names[CRANK_INDEX],
                                joint_names[COUPLER_INDEX])
    return NodeConfig(geometry=geometry, drive=DriveConfig(role=role, **drive),
                      **node_wide, **{name: merged[name] for name in CRANK_PARAMETERS})


#: iscm_node's parameters, for the node skeleton.
TABLE = NodeTable(NODE_NAME, PARAMETERS, build_config)


def unknown_parameter_warnings(names: Iterable[Any]) -> list[str]:
    """One warning per name that is not a parameter of iscm_node."""
    return TABLE.unknown_parameter_warnings(names)

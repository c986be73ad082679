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
from typing import Any, Iterable, Mapping, Optional

from iscm_ros.interface import (COUPLER_INDEX, CRANK_INDEX, DEFAULT_JOINT_NAMES, EXECUTORS,
                                MAX_PUBLISH_RATE)
from iscm_ros.kinematics.geometry import (ASSEMBLY_BRANCHES, check_length, check_slider_offset,
                                          Geometry, GeometryError, MAX_LENGTH, MIN_LENGTH,
                                          MIN_SLIDER_OFFSET)
from iscm_ros.parameters import spec as machinery
from iscm_ros.parameters.drive import drive_joint_role, ISCM_DRIVE_PARAMETERS
from iscm_ros.parameters.spec import ConfigError, not_blank, ParameterSpec, refusal

MAX_CRANK_VELOCITY = 10000.0
MAX_CRANK_ACCELERATION = 1.0e6
#: What the geometry's checks of L1, L2 and L4 enforce, in words.
LENGTH_RULE = f'within [{MIN_LENGTH!r}, {MAX_LENGTH!r}] m'
SLIDER_OFFSET_RULE = f'within [{MIN_SLIDER_OFFSET!r}, {MAX_LENGTH!r}] m'


def _check_slider_offset(name: str, value: Any) -> None:
    check_slider_offset(value, name)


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
    ParameterSpec('publish_rate', 100.0, 'rate of state computation and publication',
                  unit='Hz', minimum=0.0, maximum=MAX_PUBLISH_RATE, exclusive_minimum=True),
    ParameterSpec('joint_names', list(DEFAULT_JOINT_NAMES),
                  'JointState names of the crank (theta2), slider (theta4) and '
                  'coupler (L3) joints', read_only=True, validator=check_joint_names),
    ParameterSpec('frame_id', 'base_link', 'frame of the markers (ground O at its origin)',
                  read_only=True, validator=not_blank),
    ParameterSpec('marker_rate', 10.0,
                  'rate of mechanism_markers: every N-th tick, '
                  'N = max(1, round(publish_rate / marker_rate)); 0 disables them',
                  unit='Hz', minimum=0.0, maximum=MAX_PUBLISH_RATE),
    ParameterSpec('executor', EXECUTORS[0], 'rclpy executor', read_only=True,
                  choices=EXECUTORS),
    ParameterSpec('managed', False,
                  'run as a managed (lifecycle) node: publish only once configured and '
                  'activated through ~/change_state', read_only=True),
) + ISCM_DRIVE_PARAMETERS

SPECS: dict[str, ParameterSpec] = machinery.index(PARAMETERS)
GEOMETRY_PARAMETERS = ('ground_length', 'crank_length', 'slider_offset', 'assembly_branch')
#: Parameters the ROS client library owns; accepted in files, not ours to check.
ROS_PARAMETERS = tuple(spec.name for spec in machinery.RCLPY_PARAMETERS)
DRIVE_PREFIX = 'drive.'
#: drive.* parameters the joint_state drive takes at runtime (CrankDrive.set_limits).
DRIVE_LIMIT_PARAMETERS = ('drive.timeout', 'drive.cutoff_frequency', 'drive.max_rate')


@dataclass(frozen=True)
class DriveConfig:
    """What moves the crank: the validated ``drive.*`` parameters (docs/drives.md)."""

    mode: str
    """'clock', 'oscillate' or 'joint_state'."""
    joint: str
    role: Optional[str]
    """joint_state mode: 'crank' (forward solve) or 'coupler' (inverse); None otherwise."""
    crank_side: str
    timeout: float
    cutoff_frequency: float
    max_rate: float
    offset: float
    amplitude: float
    frequency: float


@dataclass(frozen=True)
class NodeConfig:
    """A complete, validated parameter set of iscm_node."""

    geometry: Geometry
    initial_crank_angle: float
    crank_velocity: float
    crank_acceleration: float
    publish_rate: float
    joint_names: tuple[str, str, str]
    frame_id: str
    marker_rate: float
    executor: str
    managed: bool
    drive: DriveConfig

    @property
    def marker_divider(self) -> int:
        """Publish markers every this many ticks; 0 when they are disabled."""
        if self.marker_rate == 0.0:
            return 0
        return max(1, round(self.publish_rate / self.marker_rate))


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
    joint_names = tuple(merged['joint_names'])
    drive = {name[len(DRIVE_PREFIX):]: value for name, value in merged.items()
             if name.startswith(DRIVE_PREFIX)}
    role = None
    if drive['mode'] == 'joint_state':
        role = drive_joint_role(drive['joint'], joint_names[CRANK_INDEX],
                                joint_names[COUPLER_INDEX])
    return NodeConfig(
        geometry=geometry,
        joint_names=joint_names,
        drive=DriveConfig(role=role, **drive),
        **{name: merged[name] for name in SPECS
           if name not in GEOMETRY_PARAMETERS and name != 'joint_names'
           and not name.startswith(DRIVE_PREFIX)})


def unknown_parameter_warnings(names: Iterable[Any]) -> list[str]:
    """One warning per name that is not a parameter of iscm_node."""
    return machinery.unknown_parameter_warnings(names, SPECS)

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

One table (:data:`PARAMETERS`) gives the node its ParameterDescriptors and the README its
rows.  The corner's rules are not restated here: a whole parameter set is checked by
:func:`iscm_ros.suspension.build_corner_config` (hardpoints, travel range, shaker inside
it), the ``drive.*`` rows (shaker and ``joint_state`` drive) come from
:func:`iscm_ros.parameters.drive.drive_parameters`, and the node-wide ones (rates,
executor, ``managed``) are iscm_node's specs.  In ``joint_state`` mode ``drive.joint``
must be the lower-arm joint (forward solve) or the strut joint (inverse solve) of
``joint_names``.  The defaults are the compact car front corner of
``config/macpherson.yaml`` (a test keeps the two equal).  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Iterable, Mapping, Optional

from iscm_ros.interface import MACPHERSON_JOINT_NAMES
from iscm_ros.parameters import iscm_node
from iscm_ros.parameters import spec as machinery
from iscm_ros.parameters.drive import corner_joint_role, drive_parameters
from iscm_ros.parameters.ride_node import build_road_mode, RIDE_NODE_PARAMETERS, RoadMode
from iscm_ros.parameters.spec import ConfigError, not_blank, ParameterSpec, refusal
from iscm_ros.suspension.corner import MacPhersonCorner
from iscm_ros.suspension.hardpoints import HARDPOINT_NAMES, MAX_COORDINATE, SuspensionError
from iscm_ros.suspension.parameters import (build_corner_config, CORNER_PARAMETERS,
                                            DRIVE_DEFAULTS, ShakerDrive)

#: Design hardpoints [y, z] of the default corner (a left one) and what each one is.
DEFAULT_HARDPOINTS = {
    'lower_arm_inboard': ([0.230, 0.200], 'O: lower arm pivot on the body'),
    'lower_ball_joint': ([0.675, 0.165], 'A: lower ball joint (knuckle), outboard of O'),
    'strut_top': ([0.530, 0.820], 'C: top-mount pivot on the body, above A'),
    'strut_bottom': ([0.596, 0.405], 'S: a knuckle point on the strut axis C-S'),
    'wheel_center': ([0.7413, 0.300], 'W: wheel centre (knuckle), above P'),
    'contact_patch': ([0.745, 0.0], 'P: tyre contact point; P-W is the wheel plane'),
}
DEFAULT_TRAVEL = 0.08
HARDPOINT_RULE = ('[y, z] at design, ISO 8855 front view (y left, z up, origin on the ground '
                  'under the centreline); all on the side of contact_patch')
SHAKER_RULE = ('shaker rig, wheel_travel = offset + amplitude sin(2 pi frequency t), inside '
               '[-travel.rebound, travel.bump]')
#: macpherson_node's drives: the shaker rig (default), a followed joint, the ride plant.
DRIVE_MODES = ('clock', 'joint_state', 'road')
JOINT_RULE = ('the lower-arm joint (forward solve, a ride-height sensor) or the strut joint '
              '(inverse solve, a damper potentiometer) of joint_names')
MAX_RATE_RULE = 'rad/s for the lower arm, m/s for the strut'
DRIVE_PREFIX = 'drive.'


def _check_point(name: str, value: Any) -> None:
    if len(value) != 2:
        raise refusal(name, list(value), 'must be [y, z], two doubles in metres')


def _drive_spec(spec: ParameterSpec) -> ParameterSpec:
    rule = {'drive.joint': JOINT_RULE, 'drive.max_rate': MAX_RATE_RULE}.get(
        spec.name, SHAKER_RULE if spec.name in DRIVE_DEFAULTS else spec.rule)
    return replace(spec, rule=rule)


PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    ParameterSpec(f'hardpoints.{name}', point, summary, unit='m', validator=_check_point,
                  rule=HARDPOINT_RULE)
    for name, (point, summary) in ((name, DEFAULT_HARDPOINTS[name]) for name in HARDPOINT_NAMES)
) + (
    ParameterSpec('travel.bump', DEFAULT_TRAVEL, 'wheel travel limit up from design',
                  unit='m', minimum=0.0, maximum=MAX_COORDINATE, exclusive_minimum=True,
                  rule='the corner must assemble up to it'),
    ParameterSpec('travel.rebound', DEFAULT_TRAVEL, 'wheel travel limit down from design',
                  unit='m', minimum=0.0, maximum=MAX_COORDINATE, exclusive_minimum=True,
                  rule='the corner must assemble down to it'),
) + tuple(
    _drive_spec(spec) for spec in drive_parameters(
        DRIVE_MODES, MACPHERSON_JOINT_NAMES[0], 'm', DRIVE_DEFAULTS['drive.amplitude'],
        crank_side=False)
) + (
    iscm_node.SPECS['publish_rate'],
    ParameterSpec('joint_names', list(MACPHERSON_JOINT_NAMES),
                  'JointState names of the lower arm (lower_arm_angle), strut top (strut '
                  'rotation from design) and strut (strut_length) joints', read_only=True,
                  validator=iscm_node.check_joint_names),
    ParameterSpec('frame_id', 'base_link',
                  'frame of the markers: the vehicle frame, ISO 8855, origin on the ground '
                  'under the centreline', read_only=True, validator=not_blank),
    iscm_node.SPECS['marker_rate'],
    iscm_node.SPECS['executor'],
    iscm_node.SPECS['managed'],
) + RIDE_NODE_PARAMETERS

SPECS: dict[str, ParameterSpec] = machinery.index(PARAMETERS)
#: drive.* parameters the joint_state drive takes at runtime (CornerDrive.set_limits).
DRIVE_LIMIT_PARAMETERS = ('drive.timeout', 'drive.cutoff_frequency', 'drive.max_rate')


@dataclass(frozen=True)
class JointDrive:
    """The ``drive.*`` parameters of the ``joint_state`` drive (docs/drives.md)."""

    mode: str
    """'clock' (the shaker) or 'joint_state'."""
    joint: str
    role: Optional[str]
    """joint_state mode: 'lower_arm' (forward solve) or 'strut' (inverse); None otherwise."""
    timeout: float
    cutoff_frequency: float
    max_rate: float


@dataclass(frozen=True)
class MacPhersonConfig:
    """A complete, validated parameter set of macpherson_node."""

    corner: MacPhersonCorner
    drive: ShakerDrive
    """The shaker (``drive.offset``, ``drive.amplitude``, ``drive.frequency``)."""
    joint_drive: JointDrive
    publish_rate: float
    joint_names: tuple[str, str, str]
    frame_id: str
    marker_rate: float
    executor: str
    managed: bool
    road: Optional[RoadMode] = None
    """drive.mode road: the quarter car and its inputs (:mod:`.ride_node`); else None."""

    @property
    def marker_divider(self) -> int:
        """Publish markers every this many ticks; 0 when they are disabled."""
        if self.marker_rate == 0.0:
            return 0
        return max(1, round(self.publish_rate / self.marker_rate))


def plain(value: Any) -> Any:
    """Return a parameter value as check_values takes it (rclpy's array.array -> list)."""
    return value if isinstance(value, (bool, int, float, str, list)) else list(value)


def build_config(values: Mapping[str, Any]) -> MacPhersonConfig:
    """
    Validate a full parameter set (missing names take their defaults).

    Raises :class:`ConfigError` for the first invalid value, then for a corner
    :func:`~iscm_ros.suspension.build_corner_config` refuses, then, in ``joint_state``
    mode, for a ``drive.joint`` that is neither the lower-arm nor the strut joint (one
    line each).
    """
    merged = machinery.check_values(SPECS, {name: plain(value) for name, value in
                                            values.items()})
    try:
        corner = build_corner_config({name: merged[name] for name in CORNER_PARAMETERS})
    except SuspensionError as error:
        raise ConfigError(str(error)) from None
    joint_names = tuple(merged['joint_names'])
    mode, joint = merged['drive.mode'], merged['drive.joint']
    role = None if mode != 'joint_state' else corner_joint_role(joint, joint_names[0],
                                                                joint_names[2])
    return MacPhersonConfig(
        corner=corner.corner, drive=corner.drive,
        joint_drive=JointDrive(mode, joint, role,
                               *(merged[name] for name in DRIVE_LIMIT_PARAMETERS)),
        publish_rate=merged['publish_rate'], joint_names=joint_names,
        frame_id=merged['frame_id'], marker_rate=merged['marker_rate'],
        executor=merged['executor'], managed=merged['managed'],
        road=build_road_mode(merged, merged['publish_rate'], corner.corner)
        if mode == 'road' else None)


def unknown_parameter_warnings(names: Iterable[Any]) -> list[str]:
    """One warning per name that is not a parameter of macpherson_node."""
    return machinery.unknown_parameter_warnings(names, SPECS)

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
The parameters of one MacPherson corner: hardpoints, travel, shaker drive, and their rules.

The rows macpherson_node declares for its corner (:data:`HARDPOINT_PARAMETERS`,
:data:`TRAVEL_PARAMETERS`, :data:`CORNER_DRIVE_PARAMETERS`), and the rules any corner
parameter set follows, in the node and in the tools that read ``config/macpherson.yaml``.
Every value is checked by its spec (:meth:`~iscm_ros.parameters.spec.ParameterSpec.check`,
the package's one type checker: doubles follow ROS typing, ``0.0``, not ``0``), then the
corner by :class:`~iscm_ros.suspension.MacPhersonCorner` (hardpoints, travel range) and
the shaker against the travel range.  A ROS parameter file nests the names
(``hardpoints: strut_top: [y, z]``); ROS names them with dots (``hardpoints.strut_top``):
:func:`flatten_parameters` turns either form into dotted names.  :func:`build_corner_config`
and :func:`load_corner_file` raise :class:`~iscm_ros.suspension.SuspensionError` with one
line naming the parameter.  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping

from iscm_ros.drives.oscillate import sine_motion
from iscm_ros.interface import LOWER_ARM_INDEX, MACPHERSON_JOINT_NAMES, MACPHERSON_NODE_NAME
from iscm_ros.parameters.drive import CLOCK_MODE, drive_parameters, FOLLOW_MODE, ROAD_MODE
from iscm_ros.parameters.ros_yaml import load_parameter_file
from iscm_ros.parameters.spec import (check_values, ConfigError, index, ParameterSpec, plain,
                                      refusal, unknown_parameter_warnings)
from iscm_ros.suspension.corner import MacPhersonCorner
from iscm_ros.suspension.hardpoints import (HARDPOINT_NAMES, Hardpoints, MAX_COORDINATE,
                                            SuspensionError, Travel)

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
#: The shaker's default amplitude [m] (drive.amplitude).
SHAKER_AMPLITUDE = 0.02
HARDPOINT_RULE = ('[y, z] at design, ISO 8855 front view (y left, z up, origin on the ground '
                  'under the centreline); all on the side of contact_patch')
SHAKER_RULE = ('shaker rig, wheel_travel = offset + amplitude sin(2 pi frequency t), inside '
               '[-travel.rebound, travel.bump]')
#: macpherson_node's drives: the shaker rig (default), a followed joint, the ride plant.
DRIVE_MODES = (CLOCK_MODE, FOLLOW_MODE, ROAD_MODE)
JOINT_RULE = ('the lower-arm joint (forward solve, a ride-height sensor) or the strut joint '
              '(inverse solve, a damper potentiometer) of joint_names')
MAX_RATE_RULE = 'rad/s for the lower arm, m/s for the strut'
TRAVEL_NAMES = ('travel.bump', 'travel.rebound')
#: The shaker's drive.* names: wheel_travel = offset + amplitude sin(2 pi frequency t).
SHAKER_NAMES = ('drive.offset', 'drive.amplitude', 'drive.frequency')


def _check_point(name: str, value: Any) -> None:
    if len(value) != 2:
        raise refusal(name, list(value), 'must be [y, z], two doubles in metres')


def _drive_spec(spec: ParameterSpec) -> ParameterSpec:
    rule = {'drive.joint': JOINT_RULE, 'drive.max_rate': MAX_RATE_RULE}.get(
        spec.name, SHAKER_RULE if spec.name in SHAKER_NAMES else spec.rule)
    return replace(spec, rule=rule)


HARDPOINT_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    ParameterSpec(f'hardpoints.{name}', point, summary, unit='m', validator=_check_point,
                  rule=HARDPOINT_RULE)
    for name, (point, summary) in ((name, DEFAULT_HARDPOINTS[name]) for name in HARDPOINT_NAMES))
TRAVEL_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('travel.bump', DEFAULT_TRAVEL, 'wheel travel limit up from design',
                  unit='m', minimum=0.0, maximum=MAX_COORDINATE, exclusive_minimum=True,
                  rule='the corner must assemble up to it'),
    ParameterSpec('travel.rebound', DEFAULT_TRAVEL, 'wheel travel limit down from design',
                  unit='m', minimum=0.0, maximum=MAX_COORDINATE, exclusive_minimum=True,
                  rule='the corner must assemble down to it'),
)
#: Every drive.* row of macpherson_node: the shaker's and the joint_state drive's.
CORNER_DRIVE_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    _drive_spec(spec) for spec in drive_parameters(
        DRIVE_MODES, MACPHERSON_JOINT_NAMES[LOWER_ARM_INDEX], 'm', SHAKER_AMPLITUDE,
        crank_side=False))
_DRIVE_SPECS = index(CORNER_DRIVE_PARAMETERS)
#: What a corner parameter set holds: hardpoints and travel (required in a file), shaker.
CORNER_SPECS: dict[str, ParameterSpec] = index(
    HARDPOINT_PARAMETERS + TRAVEL_PARAMETERS + tuple(_DRIVE_SPECS[name] for name in SHAKER_NAMES))
CORNER_PARAMETERS = tuple(CORNER_SPECS)
#: The shaker's defaults, where a parameter file leaves them out.
DRIVE_DEFAULTS = {name: _DRIVE_SPECS[name].default for name in SHAKER_NAMES}
#: Every drive.* name of macpherson_node (its joint_state drive's too): not unknown here.
DRIVE_NAMES = tuple(_DRIVE_SPECS)
_REQUIRED = tuple(spec.name for spec in HARDPOINT_PARAMETERS + TRAVEL_PARAMETERS)


@dataclass(frozen=True)
class ShakerDrive:
    """Sinusoidal wheel travel [m]: ``offset + amplitude * sin(2 pi frequency t)``."""

    offset: float
    amplitude: float
    frequency: float

    def wheel_travel(self, time: float) -> float:
        """Return the wheel travel at ``time`` [s] (:func:`~iscm_ros.drives.sine_motion`)."""
        return sine_motion(self.offset, self.amplitude, self.frequency, time)[0]


@dataclass(frozen=True)
class CornerConfig:
    """A validated corner and its drive."""

    corner: MacPhersonCorner
    drive: ShakerDrive


def flatten_parameters(values: Mapping[Any, Any], prefix: str = '') -> dict[str, Any]:
    """Turn nested mappings into dotted names, as ROS names nested YAML parameters."""
    flat: dict[str, Any] = {}
    for key, value in values.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flat.update(flatten_parameters(value, name + '.'))
        else:
            flat[name] = value
    return flat


def corner_from_checked(values: Mapping[str, Any]) -> CornerConfig:
    """
    Return the corner and shaker of ``values``, each one already checked by its spec.

    The rules across parameters: the hardpoints and travel must make a corner
    (:class:`~iscm_ros.suspension.MacPhersonCorner`) and the shaker must stay inside the
    travel range, ``-rebound <= offset - amplitude`` and ``offset + amplitude <= bump``.
    Raises :class:`SuspensionError`, one line naming the parameter.
    """
    points = [tuple(values[f'hardpoints.{name}']) for name in HARDPOINT_NAMES]
    bump, rebound = (values[name] for name in TRAVEL_NAMES)
    corner = MacPhersonCorner(Hardpoints(*points), Travel(bump, rebound))
    offset, amplitude, frequency = (values[name] for name in SHAKER_NAMES)
    if not (-rebound <= offset - amplitude and offset + amplitude <= bump):
        raise SuspensionError(
            f'drive.offset = {offset!r} m, drive.amplitude = {amplitude!r} m: the drive '
            f'spans [{offset - amplitude!r}, {offset + amplitude!r}] m, outside the travel '
            f'range [{-rebound!r}, {bump!r}] m')
    return CornerConfig(corner, ShakerDrive(offset, amplitude, frequency))


def build_corner_config(values: Mapping[str, Any]) -> CornerConfig:
    """
    Validate the parameters of one corner (dotted or nested names).

    Hardpoints and travel limits are required; ``drive.*`` default to
    :data:`DRIVE_DEFAULTS`.  Each value is checked by its spec, then the whole by
    :func:`corner_from_checked`; :class:`SuspensionError` names the first refused one.
    """
    flat = flatten_parameters(values)
    for name in _REQUIRED:
        if name not in flat:
            raise SuspensionError(f'{name}: missing (required)')
    try:
        checked = check_values(CORNER_SPECS, {name: plain(value) for name, value in flat.items()})
    except ConfigError as error:
        raise SuspensionError(str(error)) from None
    return corner_from_checked(checked)


def unknown_corner_parameters(values: Mapping[str, Any]) -> list[str]:
    """Warnings for names under ``hardpoints.``, ``travel.``, ``drive.`` that do not exist."""
    names = [name for name in flatten_parameters(values)
             if name.split('.')[0] in ('hardpoints', 'travel', 'drive')]
    return unknown_parameter_warnings(names, CORNER_PARAMETERS + DRIVE_NAMES)


def load_corner_file(path: str, namespace: str = '/') -> tuple[CornerConfig, list[str]]:
    """Read and validate the corner of ``macpherson_node`` from a ROS parameter file."""
    try:
        values = load_parameter_file(path, node_name=MACPHERSON_NODE_NAME, namespace=namespace)
    except ConfigError as error:
        raise SuspensionError(str(error)) from None
    return build_corner_config(values), unknown_corner_parameters(values)

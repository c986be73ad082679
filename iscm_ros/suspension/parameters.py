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
The parameters of one MacPherson corner: hardpoints, travel, shaker drive.

A ROS parameter file for ``macpherson_node`` nests them (``hardpoints:
strut_top: [y, z]``); ROS names them with dots (``hardpoints.strut_top``).
:func:`flatten_parameters` turns either form into dotted names and
:func:`build_corner_config` validates them, raising :class:`SuspensionError`
with one line naming the parameter.  Doubles follow ROS typing: ``0.0``, not
``0``.  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Mapping

from iscm_ros.interface import MACPHERSON_NODE_NAME
from iscm_ros.parameters import ConfigError, load_parameter_file
from iscm_ros.parameters.drive import drive_parameters
from iscm_ros.parameters.spec import unknown_parameter_warnings
from iscm_ros.suspension.corner import MacPhersonCorner
from iscm_ros.suspension.hardpoints import HARDPOINT_NAMES, Hardpoints, SuspensionError, Travel

NODE_NAME = MACPHERSON_NODE_NAME
TRAVEL_NAMES = ('travel.bump', 'travel.rebound')
#: Shaker-rig drive of macpherson_node: wheel_travel = offset + amplitude sin(2 pi f t).
DRIVE_DEFAULTS = {'drive.offset': 0.0, 'drive.amplitude': 0.02, 'drive.frequency': 1.0}
CORNER_PARAMETERS = tuple(f'hardpoints.{name}' for name in HARDPOINT_NAMES) + TRAVEL_NAMES \
    + tuple(DRIVE_DEFAULTS)
MAX_FREQUENCY = 1.0e3
#: Every drive.* name of macpherson_node (its joint_state drive's too): not unknown here.
DRIVE_NAMES = tuple(spec.name for spec in drive_parameters(
    ('clock',), '', 'm', DRIVE_DEFAULTS['drive.amplitude'], crank_side=False))


@dataclass(frozen=True)
class ShakerDrive:
    """Sinusoidal wheel travel [m]: ``offset + amplitude * sin(2 pi frequency t)``."""

    offset: float
    amplitude: float
    frequency: float

    def wheel_travel(self, time: float) -> float:
        """Return the wheel travel at ``time`` [s]."""
        return self.offset + self.amplitude * math.sin(2.0 * math.pi * self.frequency * time)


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


def _double(name: str, value: Any) -> float:
    if type(value) is int:
        raise SuspensionError(f'{name} = {value!r} (integer): must be a double, write {value}.0')
    if type(value) is not float:
        raise SuspensionError(f'{name} = {value!r}: must be a double')
    if not math.isfinite(value):
        raise SuspensionError(f'{name} = {value!r}: must be finite')
    return value


def _point(name: str, value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SuspensionError(f'{name} = {value!r}: must be [y, z], two doubles in metres')
    if any(type(v) is int for v in value):
        raise SuspensionError(f'{name} = {list(value)!r}: must be two doubles, write '
                              f'{[float(v) if type(v) is int else v for v in value]!r}')
    if any(type(v) is not float for v in value):
        raise SuspensionError(f'{name} = {list(value)!r}: must be [y, z], two doubles in '
                              'metres')
    return (value[0], value[1])


def build_corner_config(values: Mapping[str, Any]) -> CornerConfig:
    """
    Validate the parameters of one corner (dotted or nested names).

    Hardpoints and travel limits are required; ``drive.*`` default to
    :data:`DRIVE_DEFAULTS`.  The drive must stay inside the travel range:
    ``-rebound <= offset - amplitude`` and ``offset + amplitude <= bump``.
    """
    flat = flatten_parameters(values)
    for name in CORNER_PARAMETERS[:len(HARDPOINT_NAMES) + len(TRAVEL_NAMES)]:
        if name not in flat:
            raise SuspensionError(f'{name}: missing (required)')
    points = [_point(f'hardpoints.{name}', flat[f'hardpoints.{name}'])
              for name in HARDPOINT_NAMES]
    bump, rebound = (_double(name, flat[name]) for name in TRAVEL_NAMES)
    drive = {name: _double(name, flat.get(name, default))
             for name, default in DRIVE_DEFAULTS.items()}
    corner = MacPhersonCorner(Hardpoints(*points), Travel(bump, rebound))
    offset, amplitude = drive['drive.offset'], drive['drive.amplitude']
    frequency = drive['drive.frequency']
    if not amplitude >= 0.0:
        raise SuspensionError(f'drive.amplitude = {amplitude!r} m: must be >= 0')
    if not 0.0 <= frequency <= MAX_FREQUENCY:
        raise SuspensionError(f'drive.frequency = {frequency!r} Hz: must be within '
                              f'[0.0, {MAX_FREQUENCY!r}]')
    if not (-rebound <= offset - amplitude and offset + amplitude <= bump):
        raise SuspensionError(
            f'drive.offset = {offset!r} m, drive.amplitude = {amplitude!r} m: the drive '
            f'spans [{offset - amplitude!r}, {offset + amplitude!r}] m, outside the travel '
            f'range [{-rebound!r}, {bump!r}] m')
    return CornerConfig(corner, ShakerDrive(offset, amplitude, frequency))


def unknown_corner_parameters(values: Mapping[str, Any]) -> list[str]:
    """Warnings for names under ``hardpoints.``, ``travel.``, ``drive.`` that do not exist."""
    names = [name for name in flatten_parameters(values)
             if name.split('.')[0] in ('hardpoints', 'travel', 'drive')]
    return unknown_parameter_warnings(names, CORNER_PARAMETERS + DRIVE_NAMES)


def load_corner_file(path: str, namespace: str = '/') -> tuple[CornerConfig, list[str]]:
    """Read and validate the corner of ``macpherson_node`` from a ROS parameter file."""
    try:
        values = load_parameter_file(path, node_name=NODE_NAME, namespace=namespace)
    except ConfigError as error:
        raise SuspensionError(str(error)) from None
    return build_corner_config(values), unknown_corner_parameters(values)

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
The ``drive.*`` parameters of iscm_node and macpherson_node, as :class:`ParameterSpec` data.

=========================  ======  =============  ===================  =========
name                       type    default        range / choices      read-only
=========================  ======  =============  ===================  =========
``drive.mode``             string  'clock'        node's modes         yes
``drive.joint``            string  crank joint    a joint of the node  yes
``drive.crank_side``       string  'upper'        'upper', 'lower'     yes
``drive.timeout``          double  0.5 s          (0, 3600]            no
``drive.cutoff_frequency`` double  20.0 Hz        (0, 1e5]             no
``drive.max_rate``         double  100.0 /s       (0, 1e9]             no
``drive.offset``           double  0.0            any                  no
``drive.amplitude``        double  0.5 rad|0.02 m [0, 1e3]             no
``drive.frequency``        double  1.0 Hz         [0, 1e3]             no
=========================  ======  =============  ===================  =========

Modes: ``clock`` (today's drive: iscm_node's theta2(t) polynomial, macpherson_node's
shaker sine), ``oscillate`` (iscm_node only: theta2 = offset + amplitude sin(2 pi f t)),
``joint_state`` (follow ``drive_joint_states``).  ``drive.crank_side`` exists on
iscm_node only (the root of the coupler-length inverse).  ``drive.max_rate`` is in the
driven joint's units per second: rad/s for a crank or lower arm, m/s for a coupler or
strut.  ``drive.offset``/``amplitude``/``frequency`` are the names macpherson_node's
shaker already uses (:mod:`iscm_ros.parameters.corner`); on iscm_node they are the
oscillating crank's, in rad.  Cross-parameter rules (``drive.joint`` among the node's
joints) are checked by :func:`drive_joint_role`.  ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

from iscm_ros.interface import (COUPLER_ROLE, CRANK_INDEX, CRANK_ROLE, DEFAULT_JOINT_NAMES,
                                LOWER_ARM_ROLE, STRUT_ROLE)
from iscm_ros.kinematics.inverse import CRANK_SIDES
from iscm_ros.parameters.spec import not_blank, ParameterSpec, refusal

#: The modes of ``drive.mode``: the node clock's motion (the default), iscm_node's sine,
#: and following ``drive_joint_states`` (one sample per accepted message, no timer).
CLOCK_MODE, OSCILLATE_MODE, FOLLOW_MODE = 'clock', 'oscillate', 'joint_state'
#: iscm_node's values of ``drive.mode``.
DRIVE_MODES = (CLOCK_MODE, OSCILLATE_MODE, FOLLOW_MODE)
#: macpherson_node's ride plant (:mod:`iscm_ros.parameters.ride_node`): a timer mode that
#: integrates the quarter car on its own grid.
ROAD_MODE = 'road'
DRIVE_PREFIX = 'drive.'
#: drive.* parameters the joint_state drive takes at runtime (its ``set_limits``).
DRIVE_LIMIT_PARAMETERS = ('drive.timeout', 'drive.cutoff_frequency', 'drive.max_rate')
MAX_TIMEOUT = 3600.0
MAX_CUTOFF_FREQUENCY = 1.0e5
MAX_RATE = 1.0e9
MAX_AMPLITUDE = 1.0e3
MAX_FREQUENCY = 1.0e3


@dataclass(frozen=True)
class JointDrive:
    """The validated ``drive.*`` parameters of the ``joint_state`` drive, on every node."""

    mode: str
    """The node's drive.mode; the drive follows drive_joint_states in FOLLOW_MODE."""
    joint: str
    role: Optional[str]
    """FOLLOW_MODE: the joint's role (interface.JOINT_ROLES, CORNER_JOINT_ROLES); else None."""
    timeout: float
    cutoff_frequency: float
    max_rate: float


def drive_parameters(modes: Sequence[str], joint: str, sine_unit: str,
                     sine_amplitude: float, crank_side: bool) -> tuple[ParameterSpec, ...]:
    """
    Return the ``drive.*`` specs of a node.

    ``modes`` its drive modes (the first is the default), ``joint`` the default of
    ``drive.joint``, ``sine_unit`` and ``sine_amplitude`` those of its sine drive,
    ``crank_side`` whether it has ``drive.crank_side``.
    """
    specs = [
        ParameterSpec('drive.mode', modes[0], 'what moves the mechanism', read_only=True,
                      choices=tuple(modes)),
        ParameterSpec('drive.joint', joint,
                      'joint_state mode: the JointState name followed on drive_joint_states',
                      read_only=True, validator=not_blank),
    ]
    if crank_side:
        specs.append(ParameterSpec(
            'drive.crank_side', CRANK_SIDES[0],
            "joint_state mode, coupler joint: root of the inverse, 'upper' theta2 in [0, pi], "
            "'lower' in [-pi, 0]", read_only=True, choices=CRANK_SIDES))
    specs += [
        ParameterSpec('drive.timeout', 0.5,
                      'joint_state mode: input age for WARN (ERROR at 3 times)', unit='s',
                      minimum=0.0, maximum=MAX_TIMEOUT, exclusive_minimum=True),
        ParameterSpec('drive.cutoff_frequency', 20.0,
                      'joint_state mode: cut-off of the velocity/acceleration low-pass',
                      unit='Hz', minimum=0.0, maximum=MAX_CUTOFF_FREQUENCY,
                      exclusive_minimum=True),
        ParameterSpec('drive.max_rate', 100.0,
                      'joint_state mode: a sample moving faster than this from the last '
                      'accepted one is refused', unit='joint units/s', minimum=0.0,
                      maximum=MAX_RATE, exclusive_minimum=True),
        ParameterSpec('drive.offset', 0.0, 'sine drive: centre of the motion', unit=sine_unit),
        ParameterSpec('drive.amplitude', sine_amplitude, 'sine drive: amplitude',
                      unit=sine_unit, minimum=0.0, maximum=MAX_AMPLITUDE),
        ParameterSpec('drive.frequency', 1.0, 'sine drive: frequency', unit='Hz',
                      minimum=0.0, maximum=MAX_FREQUENCY),
    ]
    return tuple(specs)


#: iscm_node: clock (default), oscillate, joint_state on the crank or the coupler joint.
ISCM_DRIVE_PARAMETERS = drive_parameters(DRIVE_MODES, DEFAULT_JOINT_NAMES[CRANK_INDEX], 'rad',
                                         0.5, crank_side=True)


def _joint_role(joint: str, *choices: tuple[str, str, str]) -> str:
    """Return the role of ``joint`` among ``(role, what, joint name)``; refuse any other."""
    for role, _, name in choices:
        if joint == name:
            return role
    alternatives = ' or the '.join(f'{what} joint {name!r}' for _, what, name in choices)
    raise refusal('drive.joint', joint, f'must be the {alternatives} (joint_names)')


def drive_joint_role(joint: str, crank_joint: str, coupler_joint: str) -> str:
    """
    Return iscm_node's 'crank' or 'coupler' for ``drive.joint``; a one-line ConfigError if neither.

    'crank': the position is theta2 (forward solve); 'coupler': it is L3 (inverse solve).
    """
    return _joint_role(joint, (CRANK_ROLE, 'crank', crank_joint),
                       (COUPLER_ROLE, 'coupler', coupler_joint))


def corner_joint_role(joint: str, lower_arm_joint: str, strut_joint: str) -> str:
    """
    Return macpherson_node's 'lower_arm' or 'strut' for ``drive.joint``; refuse any other.

    'lower_arm': the position is lower_arm_angle (forward); 'strut': strut_length (inverse).
    """
    return _joint_role(joint, (LOWER_ARM_ROLE, 'lower-arm', lower_arm_joint),
                       (STRUT_ROLE, 'strut', strut_joint))

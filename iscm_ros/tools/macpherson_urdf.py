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
URDF model of a MacPherson corner, for robot_state_publisher, RViz and Foxglove.

The root link is the vehicle frame (the node's ``frame_id``, ISO 8855: x
forward, y left, z up, origin on the ground under the centreline); the
corner lies in its y-z plane (x = 0).  Letters as in
:class:`~iscm_ros.suspension.CornerPoints`.  URDF describes a tree and the
corner is a closed loop, so the model holds it as two open chains from the
body that both reach the lower ball joint A::

    base_link --lower_arm_joint (revolute, at O)--> lower_arm
        --(fixed, A - O)--> ball_joint_from_arm                          = A
    base_link --strut_top_joint (revolute, at C)--> strut_top
        --strut_joint (prismatic along C->S)--> knuckle                  = S
            --(fixed, A - S)--> ball_joint_from_strut                     = A
            --(fixed, W - S)--> wheel (cylinder, spin axis normal to W-P) = W

Every joint origin has rpy = 0, so at design (0, 0, design strut_length)
every frame is parallel to the body's and sits on its hardpoint.  The joint
positions are exactly what ``macpherson_node`` publishes in JointState
(:data:`~iscm_ros.interface.MACPHERSON_JOINT_NAMES`, in that order):

``lower_arm_joint``
    ``lower_arm_angle``: rotation of the lower arm about O from design [rad],
    positive when its outer end rises.
``strut_top_joint``
    the strut's rotation about C from design [rad] (the knuckle turns with
    it: design camber_angle - camber_angle), positive in the same sense.
``strut_joint``
    ``strut_length`` = |C S| [m].

"Positive when the outer end rises" is a rotation about +x on a left corner
and about -x on a right one, so both revolute axes are ``(side, 0, 0)``
(side = +1 left, -1 right) and a right corner's URDF is the mirror image of
its left one.  The loop is closed kinematically, not in the URDF: with the
node's joint values forward kinematics puts ``ball_joint_from_arm`` and
``ball_joint_from_strut`` on the same point, to rounding; any other values
open it.  Nothing mimics anything.

The visuals are simple primitives (rods between the hardpoints, a damper
tube, the wheel as a cylinder of radius |W P| at W) and the inertials those
of steel rods of the same size, so tools that want one are satisfied; it is
not a dynamic model (effort and velocity limits are placeholders).  Joint
limits are the travel range widened by :data:`LIMIT_MARGIN` of it.

``macpherson-urdf`` prints the URDF of the corner in a parameter file (the
YAML of macpherson_node; its defaults without one).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Mapping, Optional, Sequence
import xml.etree.ElementTree as ElementTree

from iscm_ros.interface import (MACPHERSON_COLOURS, MACPHERSON_JOINT_NAMES, MACPHERSON_NODE_NAME,
                                TYRE_WIDTH_FRACTION)
from iscm_ros.parameters.macpherson_node import build_config
from iscm_ros.suspension import MacPhersonCorner
from iscm_ros.tools.urdf_cli import urdf_main
from iscm_ros.tools.urdf_xml import urdf_document, xml_number, xml_vector
import numpy as np

#: Link and fixed-joint names (the moving joints are named by the caller).
BASE_LINK = 'base_link'
LOWER_ARM = 'lower_arm'
STRUT_TOP = 'strut_top'
KNUCKLE = 'knuckle'
WHEEL = 'wheel'
BALL_JOINT_FROM_ARM = 'ball_joint_from_arm'
BALL_JOINT_FROM_STRUT = 'ball_joint_from_strut'
#: Joint limits extend the travel range by this fraction of it on each side.
LIMIT_MARGIN = 0.01
#: Samples of the travel range over which the strut-top rotation's range is taken.
LIMIT_SAMPLES = 1025
#: Density of the rods the inertials describe (steel) [kg/m^3].
DENSITY = 7850.0
#: Placeholders: the model is kinematic only [N m or N], [rad/s or m/s].
EFFORT_LIMIT = 1000.0
VELOCITY_LIMIT = 100.0
#: The URDF's materials: the markers' colours of the solid parts.
MATERIALS = {f'macpherson_{part}': MACPHERSON_COLOURS[part]
             for part in ('body', 'arm', 'rod', 'damper', 'knuckle', 'wheel')}

YZ = tuple[float, float]


def _origin(parent: ElementTree.Element, yz: YZ = (0.0, 0.0), roll: float = 0.0) -> None:
    ElementTree.SubElement(parent, 'origin', xyz=xml_vector(0.0, *yz),
                           rpy=xml_vector(roll, 0.0, 0.0))


def _minus(a: YZ, b: YZ) -> YZ:
    return (a[0] - b[0], a[1] - b[1])


def _roll_onto(direction: YZ) -> float:
    """Return the rotation about x that turns z onto ``direction`` (y, z)."""
    return math.atan2(-direction[0], direction[1])


def _cylinder(link: ElementTree.Element, centre: YZ, axis: YZ, radius: float, length: float,
              material: str) -> None:
    """Add a cylinder visual along ``axis`` (y, z) at ``centre`` and its inertial."""
    roll = _roll_onto(axis)
    visual = ElementTree.SubElement(link, 'visual')
    _origin(visual, centre, roll)
    shape = ElementTree.SubElement(visual, 'geometry')
    ElementTree.SubElement(shape, 'cylinder', radius=xml_number(radius), length=xml_number(length))
    ElementTree.SubElement(visual, 'material', name=material)
    mass = DENSITY * math.pi * radius * radius * length
    transverse = mass * (3.0 * radius * radius + length * length) / 12.0
    inertial = ElementTree.SubElement(link, 'inertial')
    _origin(inertial, centre, roll)
    ElementTree.SubElement(inertial, 'mass', value=xml_number(mass))
    ElementTree.SubElement(inertial, 'inertia', ixx=xml_number(transverse), ixy='0.0', ixz='0.0',
                           iyy=xml_number(transverse), iyz='0.0',
                           izz=xml_number(0.5 * mass * radius * radius))


def _rod(link: ElementTree.Element, start: YZ, end: YZ, radius: float, material: str) -> None:
    """Add a rod from ``start`` to ``end``, both in the link's frame."""
    axis = _minus(end, start)
    _cylinder(link, (0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1])), axis, radius,
              math.hypot(*axis), material)


def _joint(robot: ElementTree.Element, name: str, kind: str, parent: str, child: str,
           yz: YZ, axis: Optional[Sequence[float]] = None) -> ElementTree.Element:
    joint = ElementTree.SubElement(robot, 'joint', name=name, type=kind)
    _origin(joint, yz)
    ElementTree.SubElement(joint, 'parent', link=parent)
    ElementTree.SubElement(joint, 'child', link=child)
    if axis is not None:
        ElementTree.SubElement(joint, 'axis', xyz=xml_vector(*axis))
    return joint


def _limit(joint: ElementTree.Element, low: float, high: float) -> None:
    margin = LIMIT_MARGIN * (high - low)
    ElementTree.SubElement(joint, 'limit', lower=xml_number(low - margin),
                           upper=xml_number(high + margin), effort=xml_number(EFFORT_LIMIT),
                           velocity=xml_number(VELOCITY_LIMIT))


def strut_top_angle(corner: MacPhersonCorner, points: Sequence[YZ]) -> float:
    """
    Return the strut's rotation about C from design [rad] at ``points`` (CornerPoints).

    Measured in the corner frame (outboard, z), positive counter-clockwise:
    the sense in which the lower arm's outer end rises.
    """
    design = corner.points(0.0)
    side = corner.side

    def heading(top: YZ, bottom: YZ) -> float:
        return math.atan2(bottom[1] - top[1], side * (bottom[0] - top[0]))

    turn = heading(points[2], points[3]) - heading(design.strut_top, design.strut_bottom)
    return math.atan2(math.sin(turn), math.cos(turn))


def joint_ranges(corner: MacPhersonCorner) -> tuple[tuple[float, float], ...]:
    """Return the (low, high) of the three joint positions over the travel range."""
    low, high = corner.lower_arm_angle_range
    states = corner.states(np.linspace(low, high, LIMIT_SAMPLES))
    turn = corner.state(0.0).camber_angle - states['camber_angle']  # the knuckle turns
    return ((low, high), (float(turn.min()), float(turn.max())), corner.strut_length_range)


def build_urdf(corner: MacPhersonCorner,
               joint_names: Sequence[str] = MACPHERSON_JOINT_NAMES,
               name: str = 'macpherson', frame_id: str = BASE_LINK) -> str:
    """
    Build the URDF of ``corner`` at design (see the module docstring for the tree).

    ``joint_names`` are those of the lower arm, strut top and strut joints,
    as in the node's ``joint_names`` parameter; ``frame_id`` the root link.
    Returns the document, with an XML declaration.
    """
    arm_joint, top_joint, strut_joint = joint_names
    o, a, c, s, w, p = corner.points(0.0)[:6]
    side = corner.side
    size = max(corner.crank_length, corner.ground_length)
    radius = 0.015 * size
    strut = math.dist(c, s)
    axis = (s[0] - c[0]) / strut, (s[1] - c[1]) / strut
    wheel_radius = math.dist(w, p)
    arm_range, top_range, strut_range = joint_ranges(corner)

    robot = ElementTree.Element('robot', name=name)
    robot.append(ElementTree.Comment(
        f' MacPherson {corner.hardpoints.side} corner: L1={corner.ground_length!r} m '
        f'L2={corner.crank_length!r} m L4={corner.slider_offset!r} m; the loop closes '
        f'kinematically ({BALL_JOINT_FROM_ARM} == {BALL_JOINT_FROM_STRUT}), not in this tree; '
        'generated by iscm_ros.tools.macpherson_urdf '))
    for material, rgba in MATERIALS.items():
        element = ElementTree.SubElement(robot, 'material', name=material)
        ElementTree.SubElement(element, 'color', rgba=xml_vector(*rgba))

    # The body: the pivots O and C as pins along x.  The root carries no inertial (KDL).
    base = ElementTree.SubElement(robot, 'link', name=frame_id)
    for pivot in (o, c):
        visual = ElementTree.SubElement(base, 'visual')
        ElementTree.SubElement(visual, 'origin', xyz=xml_vector(0.0, *pivot),
                               rpy=xml_vector(0.0, 0.5 * math.pi, 0.0))
        shape = ElementTree.SubElement(visual, 'geometry')
        ElementTree.SubElement(shape, 'cylinder', radius=xml_number(2.0 * radius),
                               length=xml_number(6.0 * radius))
        ElementTree.SubElement(visual, 'material', name='macpherson_body')

    link = ElementTree.SubElement(robot, 'link', name=LOWER_ARM)  # frame at O
    _rod(link, (0.0, 0.0), _minus(a, o), 1.5 * radius, 'macpherson_arm')
    ElementTree.SubElement(robot, 'link', name=BALL_JOINT_FROM_ARM)
    link = ElementTree.SubElement(robot, 'link', name=STRUT_TOP)  # frame at C: the piston rod
    _rod(link, (0.0, 0.0), (strut_range[0] * axis[0], strut_range[0] * axis[1]), radius,
         'macpherson_rod')
    link = ElementTree.SubElement(robot, 'link', name=KNUCKLE)  # frame at S
    tube = 0.5 * strut_range[0]
    _rod(link, (0.0, 0.0), (-tube * axis[0], -tube * axis[1]), 3.0 * radius,
         'macpherson_damper')
    _rod(link, (0.0, 0.0), _minus(a, s), 1.5 * radius, 'macpherson_knuckle')
    _rod(link, _minus(a, s), _minus(w, s), 1.5 * radius, 'macpherson_knuckle')
    ElementTree.SubElement(robot, 'link', name=BALL_JOINT_FROM_STRUT)
    link = ElementTree.SubElement(robot, 'link', name=WHEEL)  # frame at W
    plane = _minus(w, p)
    _cylinder(link, (0.0, 0.0), (plane[1], -plane[0]), wheel_radius,
              TYRE_WIDTH_FRACTION * wheel_radius, 'macpherson_wheel')

    _limit(_joint(robot, arm_joint, 'revolute', frame_id, LOWER_ARM, o, (side, 0.0, 0.0)),
           *arm_range)
    _joint(robot, f'{BALL_JOINT_FROM_ARM}_joint', 'fixed', LOWER_ARM, BALL_JOINT_FROM_ARM,
           _minus(a, o))
    _limit(_joint(robot, top_joint, 'revolute', frame_id, STRUT_TOP, c, (side, 0.0, 0.0)),
           *top_range)
    _limit(_joint(robot, strut_joint, 'prismatic', STRUT_TOP, KNUCKLE, (0.0, 0.0),
                  (0.0, *axis)), *strut_range)
    _joint(robot, f'{BALL_JOINT_FROM_STRUT}_joint', 'fixed', KNUCKLE, BALL_JOINT_FROM_STRUT,
           _minus(a, s))
    _joint(robot, f'{WHEEL}_joint', 'fixed', KNUCKLE, WHEEL, _minus(w, s))

    return urdf_document(robot)


def _build(values: Mapping[str, Any], name: str) -> str:
    config = build_config(values)
    return build_urdf(config.corner, config.joint_names, name, config.frame_id)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``macpherson-urdf`` (see :func:`~iscm_ros.tools.urdf_cli.urdf_main`)."""
    return urdf_main(
        'macpherson-urdf',
        'Print the URDF of the MacPherson corner of a parameter file (the YAML '
        'of macpherson_node; its defaults without one).',
        MACPHERSON_NODE_NAME, 'macpherson', _build, argv)


if __name__ == '__main__':
    sys.exit(main())

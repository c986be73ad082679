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
URDF model of the ISCM, for robot_state_publisher, RViz and Foxglove.

URDF describes a tree, and the ISCM is a closed loop, so the model holds
the loop as two open chains from ``base_link`` that both end at the crank
tip A::

    base_link --crank_joint (continuous z, at O)--> crank_link
        --crank_tip_joint (fixed, (L2, 0, 0))--> crank_tip              = A
    base_link --slider_joint (continuous z, at C = (L1, 0, 0))--> slider_link
        --slider_block_joint (fixed, (L4, 0, 0), yaw s*90 deg)--> slider_block  = B
        --coupler_joint (prismatic x)--> coupler_tip                    = A

The yaw of ``slider_block_joint`` (s = +1 on the 'positive' branch, -1 on
the 'negative' one) turns its x axis from the slider arm C->B onto the
coupler direction B->A, so the prismatic coordinate is the coupler length L3.
The loop is closed kinematically, not in the URDF: with the JointState that
iscm_node publishes (theta2, theta4, L3) forward kinematics puts
``crank_tip`` and ``coupler_tip`` at the same point, to rounding.  Nothing
mimics anything; any other joint values open the loop.

The visuals are simple primitives sized from the link lengths and the
inertials those of aluminium rods of the same size, so tools that want one
are satisfied; it is not a dynamic model (``effort`` is a placeholder).
Joint positions are those of the node: angles wrapped to (-pi, pi].

``iscm-urdf`` prints the URDF for the geometry in a parameter file (the
same YAML as the node's).
"""

from __future__ import annotations

import math
import sys
from typing import Any, Mapping, Optional, Sequence
import xml.etree.ElementTree as ElementTree

from iscm_ros.interface import COLOURS, DEFAULT_JOINT_NAMES, NODE_NAME
from iscm_ros.kinematics import Geometry
from iscm_ros.parameters import build_config, MAX_CRANK_VELOCITY
from iscm_ros.tools.urdf_cli import urdf_main
from iscm_ros.tools.urdf_xml import urdf_document, xml_number, xml_vector

#: Link and fixed-joint names of the model (the moving joints are named by the caller).
BASE_LINK = 'base_link'
CRANK_LINK = 'crank_link'
CRANK_TIP = 'crank_tip'
SLIDER_LINK = 'slider_link'
SLIDER_BLOCK = 'slider_block'
COUPLER_TIP = 'coupler_tip'
CRANK_TIP_JOINT = 'crank_tip_joint'
SLIDER_BLOCK_JOINT = 'slider_block_joint'
#: The prismatic limits extend the true travel of L3 by this fraction of it on each side.
COUPLER_LIMIT_MARGIN = 0.01
#: Density of the rods the inertials describe (aluminium) [kg/m^3].
DENSITY = 2700.0
#: Placeholder joint effort limit [N m or N]: the model is kinematic only.
EFFORT_LIMIT = 1000.0

#: URDF material name -> RGBA, the colours of the markers.
_MATERIALS = {'iscm_' + part: COLOURS[part]
              for part in ('ground', 'crank', 'slider', 'coupler', 'pin')}


def _origin(parent: ElementTree.Element, xyz: Sequence[float] = (0.0, 0.0, 0.0),
            rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
    ElementTree.SubElement(parent, 'origin', xyz=xml_vector(*xyz), rpy=xml_vector(*rpy))


class _Builder:
    """Dimensions shared by the visuals and inertials of one geometry."""

    def __init__(self, geometry: Geometry) -> None:
        self.geometry = geometry
        size = max(geometry.ground_length, geometry.crank_length)
        #: Radius of the link rods [m].
        self.radius = 0.03 * size
        #: Radius and height of the pivot pins [m].
        self.pin_radius = 0.06 * size
        self.pin_height = 0.12 * size
        #: Layer spacing in z, so that the links do not draw through each other [m].
        self.layer = 2.5 * self.radius

    def rod_along_x(self, link: ElementTree.Element, start: float, length: float, z: float,
                    material: str, inertial: bool = True) -> None:
        """Add a cylinder from x = start to x = start + length (and its inertial)."""
        centre = (start + 0.5 * length, 0.0, z)
        along_x = (0.0, 0.5 * math.pi, 0.0)  # a URDF cylinder lies along its z axis
        visual = ElementTree.SubElement(link, 'visual')
        _origin(visual, centre, along_x)
        shape = ElementTree.SubElement(visual, 'geometry')
        ElementTree.SubElement(shape, 'cylinder', radius=xml_number(self.radius),
                               length=xml_number(abs(length)))
        ElementTree.SubElement(visual, 'material', name=material)
        if inertial:
            self.cylinder_inertial(link, centre, along_x, self.radius, abs(length))

    def pin(self, link: ElementTree.Element, x: float, z: float, inertial: bool = False) -> None:
        """Add a pivot pin, a cylinder along z centred on x, 0, z."""
        visual = ElementTree.SubElement(link, 'visual')
        _origin(visual, (x, 0.0, z))
        shape = ElementTree.SubElement(visual, 'geometry')
        ElementTree.SubElement(shape, 'cylinder', radius=xml_number(self.pin_radius),
                               length=xml_number(self.pin_height))
        ElementTree.SubElement(visual, 'material', name='iscm_pin')
        if inertial:
            self.cylinder_inertial(link, (x, 0.0, z), (0.0, 0.0, 0.0), self.pin_radius,
                                   self.pin_height)

    def block(self, link: ElementTree.Element, z: float) -> None:
        """Add the sliding block at B (a box along the coupler, x) and its inertial."""
        size = (6.0 * self.radius, 4.0 * self.radius, 4.0 * self.radius)
        visual = ElementTree.SubElement(link, 'visual')
        _origin(visual, (0.0, 0.0, z))
        shape = ElementTree.SubElement(visual, 'geometry')
        ElementTree.SubElement(shape, 'box', size=xml_vector(*size))
        ElementTree.SubElement(visual, 'material', name='iscm_slider')
        mass = DENSITY * size[0] * size[1] * size[2]
        self.inertial(link, (0.0, 0.0, z), (0.0, 0.0, 0.0), mass,
                      (mass * (size[1] ** 2 + size[2] ** 2) / 12.0,
                       mass * (size[0] ** 2 + size[2] ** 2) / 12.0,
                       mass * (size[0] ** 2 + size[1] ** 2) / 12.0))

    def cylinder_inertial(self, link: ElementTree.Element, xyz: Sequence[float],
                          rpy: Sequence[float], radius: float, length: float) -> None:
        """Add the inertial of a solid cylinder whose axis is z of (xyz, rpy)."""
        mass = DENSITY * math.pi * radius * radius * length
        transverse = mass * (3.0 * radius * radius + length * length) / 12.0
        self.inertial(link, xyz, rpy, mass, (transverse, transverse, 0.5 * mass * radius ** 2))

    @staticmethod
    def inertial(link: ElementTree.Element, xyz: Sequence[float], rpy: Sequence[float],
                 mass: float, diagonal: Sequence[float]) -> None:
        """Add an inertial with a diagonal inertia tensor in the frame (xyz, rpy)."""
        inertial = ElementTree.SubElement(link, 'inertial')
        _origin(inertial, xyz, rpy)
        ElementTree.SubElement(inertial, 'mass', value=xml_number(mass))
        ixx, iyy, izz = diagonal
        ElementTree.SubElement(inertial, 'inertia', ixx=xml_number(ixx), ixy='0.0', ixz='0.0',
                               iyy=xml_number(iyy), iyz='0.0', izz=xml_number(izz))


def _joint(robot: ElementTree.Element, name: str, kind: str, parent: str, child: str,
           xyz: Sequence[float] = (0.0, 0.0, 0.0),
           rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> ElementTree.Element:
    joint = ElementTree.SubElement(robot, 'joint', name=name, type=kind)
    _origin(joint, xyz, rpy)
    ElementTree.SubElement(joint, 'parent', link=parent)
    ElementTree.SubElement(joint, 'child', link=child)
    if kind != 'fixed':
        axis = (1.0, 0.0, 0.0) if kind == 'prismatic' else (0.0, 0.0, 1.0)
        ElementTree.SubElement(joint, 'axis', xyz=xml_vector(*axis))
    return joint


def _limit(joint: ElementTree.Element, lower: float, upper: float, velocity: float) -> None:
    ElementTree.SubElement(joint, 'limit', lower=xml_number(lower), upper=xml_number(upper),
                           effort=xml_number(EFFORT_LIMIT), velocity=xml_number(velocity))


def coupler_limits(geometry: Geometry) -> tuple[float, float]:
    """
    Return the prismatic limits of the coupler joint [m].

    The true travel [min_coupler_length, max_coupler_length] widened by
    :data:`COUPLER_LIMIT_MARGIN` of the travel on each side, the lower
    limit kept >= 0.
    """
    low = geometry.min_coupler_length
    high = geometry.max_coupler_length
    margin = COUPLER_LIMIT_MARGIN * (high - low)
    return max(0.0, low - margin), high + margin


def build_urdf(geometry: Geometry,
               joint_names: Sequence[str] = DEFAULT_JOINT_NAMES,
               name: str = 'iscm', frame_id: str = BASE_LINK) -> str:
    """
    Build the URDF of ``geometry`` (see the module docstring for the tree).

    Parameters
    ----------
    geometry:
        A validated :class:`~iscm_ros.kinematics.geometry.Geometry`.
    joint_names:
        Names of the crank (theta2), slider (theta4) and coupler (L3) joints,
        as in the node's ``joint_names`` parameter.
    name:
        The robot name.
    frame_id:
        The root link, the node's ``frame_id`` (O at its origin).

    Returns
    -------
    str
        The URDF document, with an XML declaration.

    """
    crank_joint, slider_joint, coupler_joint = joint_names
    ground = geometry.ground_length
    crank = geometry.crank_length
    offset = geometry.slider_offset
    sign = geometry.branch_sign
    parts = _Builder(geometry)
    layer = parts.layer

    robot = ElementTree.Element('robot', name=name)
    robot.append(ElementTree.Comment(
        f' ISCM ground_length={ground!r} m crank_length={crank!r} m slider_offset={offset!r} '
        f'm assembly_branch={geometry.assembly_branch}: the loop closes kinematically '
        f'({CRANK_TIP} == {COUPLER_TIP}), not in this tree; generated by iscm_ros.tools.urdf '))
    for material, rgba in _MATERIALS.items():
        element = ElementTree.SubElement(robot, 'material', name=material)
        ElementTree.SubElement(element, 'color', rgba=xml_vector(*rgba))

    # Ground: the bar O-C and the pivot pins.  The root link carries no inertial (KDL).
    base = ElementTree.SubElement(robot, 'link', name=frame_id)
    parts.rod_along_x(base, 0.0, ground, -layer, 'iscm_ground', inertial=False)
    parts.pin(base, 0.0, 0.0)
    parts.pin(base, ground, 0.0)

    link = ElementTree.SubElement(robot, 'link', name=CRANK_LINK)
    parts.rod_along_x(link, 0.0, crank, layer, 'iscm_crank')
    parts.pin(link, crank, layer)
    ElementTree.SubElement(robot, 'link', name=CRANK_TIP)

    link = ElementTree.SubElement(robot, 'link', name=SLIDER_LINK)
    parts.rod_along_x(link, 0.0, offset, 2.0 * layer, 'iscm_slider')
    link = ElementTree.SubElement(robot, 'link', name=SLIDER_BLOCK)
    parts.block(link, 2.0 * layer)

    # The coupler rod is rigid with A and slides through the block at B: it reaches back
    # from A along -x by the longest coupler length.
    link = ElementTree.SubElement(robot, 'link', name=COUPLER_TIP)
    parts.rod_along_x(link, 0.0, -geometry.max_coupler_length, 3.0 * layer, 'iscm_coupler')

    # Velocity limits: |w4| <= L2 |w2| / min L3 and |L3'| <= L2 |w2| + L4 |w4| (kinematics).
    min_coupler = geometry.min_coupler_length
    slider_speed = crank * MAX_CRANK_VELOCITY / min_coupler
    joint = _joint(robot, crank_joint, 'continuous', frame_id, CRANK_LINK)
    _limit(joint, -math.pi, math.pi, MAX_CRANK_VELOCITY)
    _joint(robot, CRANK_TIP_JOINT, 'fixed', CRANK_LINK, CRANK_TIP, (crank, 0.0, 0.0))
    joint = _joint(robot, slider_joint, 'continuous', frame_id, SLIDER_LINK, (ground, 0.0, 0.0))
    _limit(joint, -math.pi, math.pi, slider_speed)
    _joint(robot, SLIDER_BLOCK_JOINT, 'fixed', SLIDER_LINK, SLIDER_BLOCK, (offset, 0.0, 0.0),
           (0.0, 0.0, sign * 0.5 * math.pi))
    joint = _joint(robot, coupler_joint, 'prismatic', SLIDER_BLOCK, COUPLER_TIP)
    _limit(joint, *coupler_limits(geometry),
           crank * MAX_CRANK_VELOCITY + offset * slider_speed)

    return urdf_document(robot)


def _build(values: Mapping[str, Any], name: str) -> str:
    config = build_config(values)
    return build_urdf(config.geometry, config.joint_names, name, config.frame_id)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``iscm-urdf`` (see :func:`~iscm_ros.tools.urdf_cli.urdf_main`)."""
    return urdf_main(
        'iscm-urdf',
        'Print the URDF of the ISCM for the geometry of a parameter file '
        '(the YAML of iscm_node; defaults without one).',
        NODE_NAME, 'iscm', _build, argv)


if __name__ == '__main__':
    sys.exit(main())

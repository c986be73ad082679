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
RViz / Foxglove markers of a MacPherson corner in front view, from its points alone.

One :class:`visualization_msgs.msg.MarkerArray`, :attr:`MacPhersonMarkers.complete`,
in namespace :data:`NAMESPACE` with stable ids, in the vehicle frame ``frame_id``
(ISO 8855: x forward, y left, z up, origin on the ground under the centreline).
The corner is drawn in the y-z plane: every position is ``(x = 0, y, z)``.
Letters as in :class:`~iscm_ros.suspension.CornerPoints`: O lower_arm_inboard,
A lower_ball_joint, C strut_top, S strut_bottom, W wheel_center, P
contact_patch, IC instant centre, RC roll centre.

=========================  ====  ================  =====================================
marker                     id    type              points
=========================  ====  ================  =====================================
body pivots (static)       0     SPHERE_LIST       O, C
ground and centreline      1     LINE_LIST         z = 0 across the box, inboard edge
(static)                                           first; y = 0 up to its top
lower arm                  10    LINE_LIST         O, A
piston rod                 11    LINE_LIST         C, S
damper body                12    LINE_LIST         S, S + tube (S -> C)
knuckle                    13    LINE_STRIP        A, S, W, P
wheel                      14    CYLINDER          at W, spin axis normal to W-P in the
                                                   y-z plane, diameter 2 |W - P|
arm line to the IC         20    LINE_LIST         the line O-A, over O, A and IC
strut-top line to the IC   21    LINE_LIST         the normal to C-S through C, over C, IC
roll-centre line           22    LINE_LIST         the line P-IC, over P, RC and IC
instant centre             23    SPHERE            IC
roll centre                24    SPHERE            RC = (0, P_z + roll_center_height)
=========================  ====  ================  =====================================

The damper body is a tube fixed to the knuckle, reaching from S towards C
by half the shortest strut length (so it never passes the top mount).

Far instant centres: :mod:`iscm_ros.suspension.corner` reports an instant
centre farther than FAR_DISTANCE (1 km) at that distance, and parallel lines
on the line P -> IC.  Drawing to 1 km would swamp the view, so every
construction line is clipped to the *drawing box*: the design points and the
centreline, widened by :data:`BOX_MARGIN` corner sizes on every side.  The
arm and strut-top lines are drawn on their exact lines (through O and A,
through C normal to C-S), towards the IC, so a capped IC does not bend them.
An IC or RC outside the box is drawn at the nearest point of the box with
alpha 0 (hidden).  Every coordinate is finite.

Sizes scale with the corner size max(|OA|, |OC|).  A right corner
(y < 0) is the mirror image of a left one.  Pure: no node here.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol, Union

from geometry_msgs.msg import Point
from iscm_ros.interface import MACPHERSON_COLOURS, TYRE_WIDTH_FRACTION
from iscm_ros.node.marker_parts import delete_all, new_marker, set_stamp, Stamp
from iscm_ros.suspension import CornerPoints, MacPhersonCorner
from visualization_msgs.msg import Marker, MarkerArray

NAMESPACE = 'macpherson'
PIVOTS_ID = 0
REFERENCE_ID = 1
LOWER_ARM_ID = 10
PISTON_ROD_ID = 11
DAMPER_ID = 12
KNUCKLE_ID = 13
WHEEL_ID = 14
ARM_LINE_ID = 20
STRUT_TOP_LINE_ID = 21
ROLL_CENTER_LINE_ID = 22
INSTANT_CENTER_ID = 23
ROLL_CENTER_ID = 24
STATIC_IDS = (PIVOTS_ID, REFERENCE_ID)
DYNAMIC_IDS = (LOWER_ARM_ID, PISTON_ROD_ID, DAMPER_ID, KNUCKLE_ID, WHEEL_ID, ARM_LINE_ID,
               STRUT_TOP_LINE_ID, ROLL_CENTER_LINE_ID, INSTANT_CENTER_ID, ROLL_CENTER_ID)
#: The drawing box reaches this many corner sizes beyond the design points and centreline:
#: a MacPherson IC lies metres inboard (config/macpherson.yaml: 1.3 to 6.8 m over its travel).
BOX_MARGIN = 10.0
#: Damper tube length as a fraction of the shortest strut length.
DAMPER_FRACTION = 0.5

YZ = tuple[float, float]


class Posed(Protocol):
    """Anything that names a position of the corner: a CornerState, the node's sample."""

    lower_arm_angle: float


class Box(NamedTuple):
    """An axis-aligned box in the y-z plane [m]."""

    y_min: float
    y_max: float
    z_min: float
    z_max: float

    def contains(self, point: YZ) -> bool:
        """Tell whether ``point`` lies in the box (boundary included)."""
        return self.y_min <= point[0] <= self.y_max and self.z_min <= point[1] <= self.z_max

    def nearest(self, point: YZ) -> YZ:
        """Return the point of the box nearest to ``point``."""
        return (min(max(point[0], self.y_min), self.y_max),
                min(max(point[1], self.z_min), self.z_max))

    def clip(self, start: YZ, end: YZ) -> tuple[YZ, YZ]:
        """
        Clip the segment ``start``-``end`` to the box (Liang-Barsky).

        A segment that misses the box collapses onto the box point nearest to
        ``start``.
        """
        low, high = 0.0, 1.0
        delta = (end[0] - start[0], end[1] - start[1])
        for axis, (lower, upper) in enumerate(((self.y_min, self.y_max),
                                               (self.z_min, self.z_max))):
            for step, room in ((-delta[axis], start[axis] - lower),
                               (delta[axis], upper - start[axis])):
                if step == 0.0:
                    if room < 0.0:
                        low, high = 1.0, 0.0
                    continue
                t = room / step
                if step < 0.0:
                    low = max(low, t)
                else:
                    high = min(high, t)
        if low > high:
            inside = self.nearest(start)
            return inside, inside
        # nearest(): an end on an edge may land a rounding error outside it.
        return (self.nearest(_along(start, delta, low)), self.nearest(_along(start, delta, high)))


def _along(start: YZ, direction: YZ, t: float) -> YZ:
    return (start[0] + t * direction[0], start[1] + t * direction[1])


def drawing_box(corner: MacPhersonCorner) -> Box:
    """Return the box the construction lines are clipped to (see the module docstring)."""
    points = corner.points(0.0)
    ys = [p[0] for p in points[:6]] + [0.0]
    zs = [p[1] for p in points[:6]] + [0.0]
    margin = BOX_MARGIN * _size(corner)
    return Box(min(ys) - margin, max(ys) + margin, min(zs) - margin, max(zs) + margin)


def line_over(box: Box, anchor: YZ, direction: YZ, *points: YZ) -> tuple[YZ, YZ]:
    """
    Return the segment of the line ``anchor + t direction`` that covers ``points``.

    The points are projected on the line; the segment from the lowest to the
    highest projection (anchor included) is clipped to ``box``.  A zero
    ``direction`` (the IC on P: every point is an IC) gives the anchor alone.
    """
    norm = math.hypot(*direction)
    if norm == 0.0:
        return box.clip(anchor, anchor)
    unit = (direction[0] / norm, direction[1] / norm)
    ts = [0.0] + [(p[0] - anchor[0]) * unit[0] + (p[1] - anchor[1]) * unit[1] for p in points]
    return box.clip(_along(anchor, unit, min(ts)), _along(anchor, unit, max(ts)))


def _size(corner: MacPhersonCorner) -> float:
    return max(corner.crank_length, corner.ground_length)


def _marker(marker_id: int, kind: int, frame_id: str, colour: str, points: int = 0) -> Marker:
    return new_marker(NAMESPACE, marker_id, kind, frame_id, MACPHERSON_COLOURS[colour], points)


def _set(point: Point, yz: YZ) -> None:
    point.x = 0.0
    point.y, point.z = yz


def _set_segment(marker: Marker, segment: tuple[YZ, YZ]) -> None:
    _set(marker.points[0], segment[0])
    _set(marker.points[1], segment[1])


def delete_all_markers(frame_id: str = 'base_link') -> MarkerArray:
    """Build an array that deletes every marker of :data:`NAMESPACE` (e.g. at shutdown)."""
    return delete_all(NAMESPACE, frame_id)


class MacPhersonMarkers:
    """
    The markers of one corner: static and moving parts in one array.

    :attr:`complete` holds them all (ids :data:`STATIC_IDS` then
    :data:`DYNAMIC_IDS`), for one latched topic: per marker tick call
    :meth:`update` and publish :attr:`complete`.  Built at design.
    """

    def __init__(self, corner: MacPhersonCorner, frame_id: str = 'base_link') -> None:
        self.corner = corner
        self.frame_id = frame_id
        self.box = drawing_box(corner)
        size = _size(corner)
        line = 0.02 * size
        self.damper_length = DAMPER_FRACTION * corner.strut_length_range[0]
        design = corner.points(0.0)

        pivots = _marker(PIVOTS_ID, Marker.SPHERE_LIST, frame_id, 'body', points=2)
        pivots.scale.x = pivots.scale.y = pivots.scale.z = 0.06 * size
        _set(pivots.points[0], design.lower_arm_inboard)
        _set(pivots.points[1], design.strut_top)
        reference = _marker(REFERENCE_ID, Marker.LINE_LIST, frame_id, 'reference', points=4)
        reference.scale.x = 0.5 * line
        inboard, outboard = ((self.box.y_min, self.box.y_max) if corner.side > 0.0
                             else (self.box.y_max, self.box.y_min))
        _set_segment(reference, ((inboard, 0.0), (outboard, 0.0)))
        _set(reference.points[2], (0.0, 0.0))
        _set(reference.points[3], (0.0, self.box.z_max))
        self.static = [pivots, reference]

        def segment(marker_id: int, colour: str, width: float) -> Marker:
            marker = _marker(marker_id, Marker.LINE_LIST, frame_id, colour, points=2)
            marker.scale.x = width
            return marker

        self.lower_arm = segment(LOWER_ARM_ID, 'arm', 1.5 * line)
        self.piston_rod = segment(PISTON_ROD_ID, 'rod', line)
        self.damper = segment(DAMPER_ID, 'damper', 3.0 * line)
        self.knuckle = _marker(KNUCKLE_ID, Marker.LINE_STRIP, frame_id, 'knuckle', points=4)
        self.knuckle.scale.x = 1.5 * line
        self.wheel = _marker(WHEEL_ID, Marker.CYLINDER, frame_id, 'wheel')
        self.arm_line = segment(ARM_LINE_ID, 'construction', 0.5 * line)
        self.strut_top_line = segment(STRUT_TOP_LINE_ID, 'construction', 0.5 * line)
        self.roll_center_line = segment(ROLL_CENTER_LINE_ID, 'roll_center', 0.5 * line)
        self.instant_center = _marker(INSTANT_CENTER_ID, Marker.SPHERE, frame_id,
                                      'construction')
        self.roll_center = _marker(ROLL_CENTER_ID, Marker.SPHERE, frame_id, 'roll_center')
        for point in (self.instant_center, self.roll_center):
            point.scale.x = point.scale.y = point.scale.z = 0.05 * size
        self.dynamic = [self.lower_arm, self.piston_rod, self.damper, self.knuckle, self.wheel,
                        self.arm_line, self.strut_top_line, self.roll_center_line,
                        self.instant_center, self.roll_center]
        self.complete = MarkerArray(markers=self.static + self.dynamic)
        self.update(design, 0)

    def update(self, points_or_state: Union[CornerPoints, Posed],
               stamp_ns: Stamp) -> MarkerArray:
        """
        Move the dynamic markers, in place, to ``points_or_state``; return :attr:`complete`.

        A :class:`~iscm_ros.suspension.CornerState` (or any :class:`Posed`,
        such as macpherson_node's sample) is turned into points through its
        ``lower_arm_angle``.  ``stamp_ns`` is integer nanoseconds
        or a ``builtin_interfaces/Time`` (copied); the static markers keep stamp
        zero (latest TF).
        """
        points = (points_or_state if isinstance(points_or_state, CornerPoints)
                  else self.corner.points(points_or_state.lower_arm_angle))
        o, a, c, s, w, p, ic, rc = points
        box = self.box
        _set_segment(self.lower_arm, (o, a))
        _set_segment(self.piston_rod, (c, s))
        rod = math.dist(c, s)
        tube = self.damper_length / rod
        _set_segment(self.damper, (s, _along(s, (c[0] - s[0], c[1] - s[1]), tube)))
        for target, source in zip(self.knuckle.points, (a, s, w, p)):
            _set(target, source)

        radius = math.dist(w, p)
        # The cylinder's z axis is the spin axis: z turned about x by alpha onto
        # (0, -sin alpha, cos alpha), the normal of the wheel plane W-P.
        alpha = math.atan2(w[1] - p[1], w[0] - p[0])
        self.wheel.pose.position.x = 0.0
        self.wheel.pose.position.y, self.wheel.pose.position.z = w
        self.wheel.pose.orientation.w = math.cos(0.5 * alpha)
        self.wheel.pose.orientation.x = math.sin(0.5 * alpha)
        self.wheel.scale.x = self.wheel.scale.y = 2.0 * radius
        self.wheel.scale.z = TYRE_WIDTH_FRACTION * radius

        _set_segment(self.arm_line, line_over(box, o, (a[0] - o[0], a[1] - o[1]), a, ic))
        side = self.corner.side  # the normal turned outboard-consistently, so a mirror image
        strut_normal = (side * (s[1] - c[1]), side * (c[0] - s[0]))
        _set_segment(self.strut_top_line, line_over(box, c, strut_normal, ic))
        _set_segment(self.roll_center_line,
                     line_over(box, p, (ic[0] - p[0], ic[1] - p[1]), rc, ic))
        for marker, centre, colour in ((self.instant_center, ic, 'construction'),
                                       (self.roll_center, rc, 'roll_center')):
            marker.pose.position.x = 0.0
            marker.pose.position.y, marker.pose.position.z = box.nearest(centre)
            marker.color.a = MACPHERSON_COLOURS[colour][3] if box.contains(centre) else 0.0
        for marker in self.dynamic:
            set_stamp(marker, stamp_ns)
        return self.complete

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
RViz / Foxglove markers of the ISCM, drawn from the state alone (no URDF, no TF).

Two :class:`visualization_msgs.msg.MarkerArray` messages, both in namespace
:data:`NAMESPACE` with stable ids, in the node's ``frame_id`` (O at its
origin, the mechanism in its x-y plane, z = 0):

======================  ======  ===========================  =================
marker                  id      type                         points
======================  ======  ===========================  =================
ground O-C (static)     0       LINE_LIST                    O, C
pivot O (static)        1       CYLINDER                     O
pivot C (static)        2       CYLINDER                     C
crank O-A               10      LINE_LIST                    O, A
slider arm C-B          11      LINE_LIST                    C, B
coupler B->A            12      ARROW                        B, A
joint A                 13      SPHERE                       A
joint B                 14      SPHERE                       B
coupler length label    15      TEXT_VIEW_FACING             above mid B-A
======================  ======  ===========================  =================

The static array depends on the geometry only: publish it once on a
transient-local topic (and again after a geometry change).  The dynamic
array is preallocated by :class:`MechanismMarkers` and updated in place from
a :class:`~iscm_ros.kinematics.MechanismState`, so a tick allocates nothing
but the label string.  Sizes scale with max(L1, L2).  Pure: no node here.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence, Union

from geometry_msgs.msg import Point
from iscm_ros.interface import COLOURS
from iscm_ros.kinematics import Geometry, MechanismState
from iscm_ros.kinematics.points import mechanism_points
from iscm_ros.node.marker_parts import delete_all, new_marker, set_stamp, Stamp
from visualization_msgs.msg import Marker, MarkerArray

NAMESPACE = 'iscm'
GROUND_ID = 0
PIVOT_O_ID = 1
PIVOT_C_ID = 2
CRANK_ID = 10
SLIDER_ARM_ID = 11
COUPLER_ID = 12
JOINT_A_ID = 13
JOINT_B_ID = 14
LABEL_ID = 15
STATIC_IDS = (GROUND_ID, PIVOT_O_ID, PIVOT_C_ID)
DYNAMIC_IDS = (CRANK_ID, SLIDER_ARM_ID, COUPLER_ID, JOINT_A_ID, JOINT_B_ID, LABEL_ID)


class _Sizes(NamedTuple):
    line: float
    pin: float
    pin_height: float
    sphere: float
    text: float


def _sizes(geometry: Geometry) -> _Sizes:
    size = max(geometry.ground_length, geometry.crank_length)
    return _Sizes(line=0.04 * size, pin=0.12 * size, pin_height=0.05 * size,
                  sphere=0.09 * size, text=0.08 * size)


def _marker(marker_id: int, kind: int, frame_id: str, rgba: tuple[float, ...],
            points: int = 0) -> Marker:
    return new_marker(NAMESPACE, marker_id, kind, frame_id, rgba, points)


def _set_point(point: Point, xy: tuple[float, float], z: float = 0.0) -> None:
    point.x, point.y = xy
    point.z = z


def build_static_markers(geometry: Geometry, frame_id: str = 'base_link') -> MarkerArray:
    """
    Build the markers that depend on the geometry only.

    The ground line O-C and the pivots O and C, stamped zero (latest TF),
    with no lifetime: publish once, transient-local.
    """
    sizes = _sizes(geometry)
    origin = (0.0, 0.0)
    pivot_c = (geometry.ground_length, 0.0)
    ground = _marker(GROUND_ID, Marker.LINE_LIST, frame_id, COLOURS['ground'], points=2)
    ground.scale.x = sizes.line
    _set_point(ground.points[0], origin)
    _set_point(ground.points[1], pivot_c)
    pivots = []
    for marker_id, centre in ((PIVOT_O_ID, origin), (PIVOT_C_ID, pivot_c)):
        pivot = _marker(marker_id, Marker.CYLINDER, frame_id, COLOURS['pin'])
        pivot.pose.position.x, pivot.pose.position.y = centre
        pivot.scale.x = pivot.scale.y = sizes.pin
        pivot.scale.z = sizes.pin_height
        pivots.append(pivot)
    return MarkerArray(markers=[ground] + pivots)


def build_dynamic_markers(geometry: Geometry, frame_id: str = 'base_link') -> MarkerArray:
    """
    Preallocate the moving markers, ids :data:`DYNAMIC_IDS` in that order.

    Their points are zero until :func:`update_dynamic_markers` fills them.
    """
    sizes = _sizes(geometry)
    crank = _marker(CRANK_ID, Marker.LINE_LIST, frame_id, COLOURS['crank'], points=2)
    crank.scale.x = sizes.line
    slider = _marker(SLIDER_ARM_ID, Marker.LINE_LIST, frame_id, COLOURS['slider'], points=2)
    slider.scale.x = sizes.line
    coupler = _marker(COUPLER_ID, Marker.ARROW, frame_id, COLOURS['coupler'], points=2)
    coupler.scale.x = 0.75 * sizes.line           # shaft diameter
    coupler.scale.y = 2.0 * sizes.line            # head diameter
    coupler.scale.z = 3.0 * sizes.line            # head length
    joints = []
    for marker_id in (JOINT_A_ID, JOINT_B_ID):
        joint = _marker(marker_id, Marker.SPHERE, frame_id, COLOURS['joint'])
        joint.scale.x = joint.scale.y = joint.scale.z = sizes.sphere
        joints.append(joint)
    label = _marker(LABEL_ID, Marker.TEXT_VIEW_FACING, frame_id, COLOURS['label'])
    label.scale.z = sizes.text  # text height; x and y are unused but kept > 0
    label.scale.x = label.scale.y = sizes.text
    label.text = 'L3 = ? mm'
    return MarkerArray(markers=[crank, slider, coupler] + joints + [label])


def update_dynamic_markers(markers: Union[MarkerArray, Sequence[Marker]], geometry: Geometry,
                           state: MechanismState, stamp: Stamp) -> None:
    """
    Update, in place, the array made by :func:`build_dynamic_markers`.

    ``stamp`` is a ``builtin_interfaces/Time`` (copied) or integer
    nanoseconds; ``markers`` the array or its ``markers`` list.
    """
    crank, slider, coupler, joint_a, joint_b, label = (
        markers.markers if isinstance(markers, MarkerArray) else markers)
    points = mechanism_points(geometry, state)
    _set_point(crank.points[0], points.o)
    _set_point(crank.points[1], points.a)
    _set_point(slider.points[0], points.c)
    _set_point(slider.points[1], points.b)
    _set_point(coupler.points[0], points.b)
    _set_point(coupler.points[1], points.a)
    joint_a.pose.position.x, joint_a.pose.position.y = points.a
    joint_b.pose.position.x, joint_b.pose.position.y = points.b
    label.pose.position.x = 0.5 * (points.a[0] + points.b[0])
    label.pose.position.y = 0.5 * (points.a[1] + points.b[1])
    label.pose.position.z = 2.0 * label.scale.z
    label.text = f'L3 = {state.coupler_length * 1e3:.3f} mm'
    for marker in (crank, slider, coupler, joint_a, joint_b, label):
        set_stamp(marker, stamp)


def delete_all_markers(frame_id: str = 'base_link') -> MarkerArray:
    """Build an array that deletes every marker of :data:`NAMESPACE` (e.g. at shutdown)."""
    return delete_all(NAMESPACE, frame_id)


class MechanismMarkers:
    """
    The static and the preallocated dynamic markers of one ISCM.

    :attr:`complete` holds both (the same Marker objects), for one latched
    topic: per marker tick call :meth:`update` and publish :attr:`complete`.
    After a geometry change call :meth:`set_geometry`.
    """

    def __init__(self, geometry: Geometry, frame_id: str = 'base_link') -> None:
        self.frame_id = frame_id
        self.set_geometry(geometry)

    def set_geometry(self, geometry: Geometry) -> MarkerArray:
        """Adopt a new geometry; returns the rebuilt static array."""
        self.geometry = geometry
        self.static = build_static_markers(geometry, self.frame_id)
        self.dynamic = build_dynamic_markers(geometry, self.frame_id)
        self.complete = MarkerArray(markers=self.static.markers + self.dynamic.markers)
        return self.static

    def update(self, state: MechanismState, stamp: Stamp) -> MarkerArray:
        """Update the dynamic array in place from ``state``; returns it."""
        update_dynamic_markers(self.dynamic, self.geometry, state, stamp)
        return self.dynamic

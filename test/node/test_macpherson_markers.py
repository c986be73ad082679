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

"""Tests of the MacPherson corner markers (iscm_ros.node.macpherson_markers): pure, no node."""

import math
from pathlib import Path

from builtin_interfaces.msg import Time
from iscm_ros.node.macpherson_markers import (ARM_LINE_ID, Box, DAMPER_ID, delete_all_markers,
                                              DYNAMIC_IDS, INSTANT_CENTER_ID, KNUCKLE_ID,
                                              LOWER_ARM_ID, MacPhersonMarkers, NAMESPACE,
                                              PISTON_ROD_ID, PIVOTS_ID, ROLL_CENTER_ID,
                                              ROLL_CENTER_LINE_ID, STATIC_IDS,
                                              STRUT_TOP_LINE_ID, WHEEL_ID)
from iscm_ros.node.macpherson_node import corner_sample
from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.suspension import Hardpoints, MacPhersonCorner, Travel
import numpy as np
import pytest
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

CONFIG = Path(__file__).resolve().parents[2] / 'config' / 'macpherson.yaml'
ON_LINE_M = 1e-9


def _design_corner():
    return load_corner_file(str(CONFIG))[0].corner


def _mirrored(corner):
    return MacPhersonCorner(corner.hardpoints.mirrored(), corner.travel)


def _parallel_corner():
    """Build a corner with a vertical strut and a horizontal arm at design: IC at infinity."""
    return MacPhersonCorner(Hardpoints((0.23, 0.2), (0.675, 0.2), (0.60, 0.82), (0.60, 0.405),
                                       (0.74, 0.30), (0.745, 0.0)), Travel(0.05, 0.05))


def _angles(corner, count=41):
    low, high = corner.lower_arm_angle_range
    return np.concatenate([np.linspace(low, high, count), [0.0]])


def _by_id(array):
    return {marker.id: marker for marker in array.markers}


def _yz(point):
    return np.array([point.y, point.z])


def _position(marker):
    return np.array([marker.pose.position.y, marker.pose.position.z])


def _all_coordinates(marker):
    """Every number that places the marker."""
    pose = marker.pose
    values = [pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
              pose.orientation.y, pose.orientation.z, pose.orientation.w,
              marker.scale.x, marker.scale.y, marker.scale.z]
    for point in marker.points:
        values += [point.x, point.y, point.z]
    return values


def _distance_to_segment(point, segment):
    start, end = (np.asarray(p, dtype=float) for p in segment)
    delta = end - start
    t = np.clip(np.dot(point - start, delta) / np.dot(delta, delta), 0.0, 1.0)
    return float(np.linalg.norm(point - (start + t * delta)))


def _spin_axis(wheel):
    """Return (y, z) of the cylinder's z axis: z turned by the quaternion (w, x, 0, 0)."""
    q = wheel.pose.orientation
    assert q.x ** 2 + q.w ** 2 == pytest.approx(1.0)
    return np.array([-2.0 * q.x * q.w, q.w ** 2 - q.x ** 2])


def _segment(marker):
    return _yz(marker.points[0]), _yz(marker.points[1])


def _check_frame_and_finite(array, frame_id):
    assert isinstance(array, MarkerArray)
    assert [m.id for m in array.markers] == list(STATIC_IDS + DYNAMIC_IDS)
    for marker in array.markers:
        assert marker.header.frame_id == frame_id
        assert marker.ns == NAMESPACE
        assert marker.action == Marker.ADD
        values = _all_coordinates(marker)
        assert all(math.isfinite(v) for v in values), marker.id
        assert marker.pose.position.x == 0.0
        assert all(point.x == 0.0 for point in marker.points)
        assert marker.scale.x > 0.0
        if marker.type not in (Marker.LINE_LIST, Marker.LINE_STRIP):
            assert marker.scale.y > 0.0 and marker.scale.z > 0.0


@pytest.mark.parametrize('mirror', [False, True], ids=['left', 'right'])
def test_parts_sit_on_the_corner_points(mirror):
    corner = _design_corner()
    if mirror:
        corner = _mirrored(corner)
    markers = MacPhersonMarkers(corner, 'chassis')
    static = _by_id(markers.complete)
    design = corner.points(0.0)
    assert np.allclose(_yz(static[PIVOTS_ID].points[0]), design.lower_arm_inboard)
    assert np.allclose(_yz(static[PIVOTS_ID].points[1]), design.strut_top)
    for angle in _angles(corner):
        points = corner.points(float(angle))
        array = markers.update(points, 1_500_000_000)
        assert array is markers.complete
        _check_frame_and_finite(array, 'chassis')
        by_id = _by_id(array)
        o, a, c, s, w, p, ic, rc = (np.array(v) for v in points)
        assert markers.box.contains(points.instant_center)  # so every line reaches its IC
        assert markers.box.contains(points.roll_center)
        assert np.allclose(_segment(by_id[LOWER_ARM_ID]), [o, a], atol=1e-15)
        assert np.allclose(_segment(by_id[PISTON_ROD_ID]), [c, s], atol=1e-15)
        damper = _segment(by_id[DAMPER_ID])
        assert np.allclose(damper[0], s)
        assert _distance_to_segment(damper[1], (s, c)) < ON_LINE_M  # along S -> C, short of C
        assert np.linalg.norm(damper[1] - s) < np.linalg.norm(c - s)
        assert np.allclose([_yz(q) for q in by_id[KNUCKLE_ID].points], [a, s, w, p],
                           atol=1e-15)

        wheel = by_id[WHEEL_ID]
        assert np.allclose(_position(wheel), w)
        radius = np.linalg.norm(w - p)
        assert wheel.scale.x == pytest.approx(2.0 * radius)
        assert wheel.scale.y == pytest.approx(2.0 * radius)
        assert wheel.pose.orientation.y == 0.0 and wheel.pose.orientation.z == 0.0
        # The cylinder axis (its z axis, turned about x) is normal to the wheel plane W-P.
        assert abs(np.dot(_spin_axis(wheel), (w - p) / radius)) < 1e-12

        arm_line = _segment(by_id[ARM_LINE_ID])
        strut_line = _segment(by_id[STRUT_TOP_LINE_ID])
        roll_line = _segment(by_id[ROLL_CENTER_LINE_ID])
        for point in (o, a, ic):
            assert _distance_to_segment(point, arm_line) < ON_LINE_M
        for point in (c, ic):
            assert _distance_to_segment(point, strut_line) < ON_LINE_M
        strut_direction = strut_line[1] - strut_line[0]
        assert abs(np.dot(strut_direction, c - s)) < 1e-9 * np.linalg.norm(strut_direction)
        for point in (p, rc, ic):
            assert _distance_to_segment(point, roll_line) < ON_LINE_M
        assert rc[0] == 0.0
        assert np.allclose(_position(by_id[INSTANT_CENTER_ID]), ic)
        assert np.allclose(_position(by_id[ROLL_CENTER_ID]), rc)
        assert by_id[INSTANT_CENTER_ID].color.a > 0.0 and by_id[ROLL_CENTER_ID].color.a > 0.0


def test_state_input_and_stamps():
    corner = _design_corner()
    markers = MacPhersonMarkers(corner)
    state = corner.state_at_wheel_travel(0.03)
    from_state = [_all_coordinates(m) for m in markers.update(state, 7).markers]
    sample = corner_sample(corner, corner.state(0.0).camber_angle, state, 0.1)
    assert [_all_coordinates(m) for m in markers.update(sample, 7).markers] == from_state
    from_points = [_all_coordinates(m) for m in markers.update(
        corner.points(state.lower_arm_angle), Time(sec=3, nanosec=4)).markers]
    assert from_state == from_points
    by_id = _by_id(markers.complete)
    for marker_id in DYNAMIC_IDS:
        assert (by_id[marker_id].header.stamp.sec, by_id[marker_id].header.stamp.nanosec) \
            == (3, 4)
    markers.update(state, 2_000_000_005)
    assert (by_id[WHEEL_ID].header.stamp.sec, by_id[WHEEL_ID].header.stamp.nanosec) == (2, 5)
    for marker_id in STATIC_IDS:
        assert by_id[marker_id].header.stamp.sec == 0
        assert by_id[marker_id].header.stamp.nanosec == 0
    assert markers.complete.markers[0].header.frame_id == 'base_link'


def test_right_corner_is_the_mirror_image():
    left = _design_corner()
    right = _mirrored(left)
    left_markers, right_markers = MacPhersonMarkers(left), MacPhersonMarkers(right)
    for angle in _angles(left, 21):
        left_array = left_markers.update(left.points(float(angle)), 0)
        right_array = right_markers.update(right.points(float(angle)), 0)
        for one, other in zip(left_array.markers, right_array.markers):
            assert one.id == other.id and one.type == other.type
            assert [q.x for q in one.points] == [q.x for q in other.points]
            assert [q.z for q in one.points] == pytest.approx(
                [q.z for q in other.points], abs=1e-12)
            assert [q.y for q in one.points] == pytest.approx(
                [-q.y for q in other.points], abs=1e-12)
            assert one.pose.position.y == pytest.approx(-other.pose.position.y, abs=1e-12)
            assert one.pose.position.z == pytest.approx(other.pose.position.z, abs=1e-12)
            assert one.color.a == other.color.a
        # The wheel's axis (undirected) mirrors: (axis_y, axis_z) -> +-(-axis_y, axis_z).
        left_axis, right_axis = (_spin_axis(_by_id(array)[WHEEL_ID])
                                 for array in (left_array, right_array))
        mirrored = np.array([-left_axis[0], left_axis[1]])
        assert abs(mirrored[0] * right_axis[1] - mirrored[1] * right_axis[0]) < 1e-12


@pytest.mark.parametrize('mirror', [False, True], ids=['left', 'right'])
def test_far_instant_centre_is_clipped_to_the_box(mirror):
    corner = _parallel_corner()
    if mirror:
        corner = _mirrored(corner)
    markers = MacPhersonMarkers(corner)
    box = markers.box
    assert box.y_min <= 0.0 <= box.y_max  # the centreline is in the box
    points = corner.points(0.0)
    ic = np.array(points.instant_center)
    assert np.linalg.norm(ic - points.contact_patch) == pytest.approx(1.0e3)  # capped
    array = markers.update(points, 0)
    _check_frame_and_finite(array, 'base_link')
    by_id = _by_id(array)
    o, a, c, s = (np.array(v) for v in points[:4])
    for marker_id, anchors in ((ARM_LINE_ID, (o, a)), (STRUT_TOP_LINE_ID, (c,))):
        segment = _segment(by_id[marker_id])
        assert all(box.contains(tuple(end)) for end in segment)
        for anchor in anchors:
            assert _distance_to_segment(anchor, segment) < ON_LINE_M
        # It runs on to the box's edge, towards the (far) IC.
        far_end = max(segment, key=lambda end: np.dot(end - anchors[0], ic - anchors[0]))
        assert min(abs(far_end[0] - box.y_min), abs(far_end[0] - box.y_max),
                   abs(far_end[1] - box.z_min), abs(far_end[1] - box.z_max)) < 1e-12
    # Parallel lines: the arm line and the strut-top line stay parallel when drawn.
    arm, strut = (np.subtract(*_segment(by_id[i])) for i in (ARM_LINE_ID, STRUT_TOP_LINE_ID))
    assert abs(arm[0] * strut[1] - arm[1] * strut[0]) < 1e-12 * np.dot(arm, arm) ** 0.5 \
        * np.dot(strut, strut) ** 0.5
    roll_line = _segment(by_id[ROLL_CENTER_LINE_ID])
    assert all(box.contains(tuple(end)) for end in roll_line)
    assert _distance_to_segment(np.array(points.contact_patch), roll_line) < ON_LINE_M
    instant = by_id[INSTANT_CENTER_ID]
    assert instant.color.a == 0.0  # hidden, parked on the box
    assert box.contains(tuple(_position(instant)))
    assert by_id[ROLL_CENTER_ID].color.a > 0.0 or not box.contains(points.roll_center)


def test_box_clip():
    box = Box(-1.0, 1.0, 0.0, 2.0)
    assert box.clip((-3.0, 1.0), (3.0, 1.0)) == ((-1.0, 1.0), (1.0, 1.0))
    assert box.clip((0.0, 1.0), (0.5, 1.5)) == ((0.0, 1.0), (0.5, 1.5))
    assert box.clip((0.0, 1.0), (0.0, 1.0e3)) == ((0.0, 1.0), (0.0, 2.0))
    # A segment that misses collapses onto the box point nearest its start.
    assert box.clip((5.0, 5.0), (6.0, 6.0)) == ((1.0, 2.0), (1.0, 2.0))
    assert box.clip((5.0, 1.0), (5.0, 1.5)) == ((1.0, 1.0), (1.0, 1.0))


def test_delete_all():
    array = delete_all_markers('chassis')
    assert len(array.markers) == 1
    assert array.markers[0].action == Marker.DELETEALL
    assert array.markers[0].ns == NAMESPACE

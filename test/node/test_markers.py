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

"""Tests of the RViz markers (iscm_ros.node.markers): pure, no node."""

import math

from builtin_interfaces.msg import Time
from iscm_ros.interface import COLOURS
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.kinematics.points import mechanism_points
from iscm_ros.node.markers import (build_dynamic_markers, build_static_markers, delete_all_markers,
                                   DYNAMIC_IDS, MechanismMarkers, NAMESPACE, STATIC_IDS,
                                   update_dynamic_markers)
import numpy as np
import pytest
from visualization_msgs.msg import Marker, MarkerArray

pytestmark = pytest.mark.ros

GEOMETRIES = [
    Geometry(0.030, 0.010, 0.005, 'positive'),
    Geometry(0.030, 0.010, 0.005, 'negative'),
    Geometry(0.010, 0.030, 0.005, 'positive'),
    Geometry(2.0, 0.5, 1.49, 'negative'),
]


def _by_id(array):
    return {marker.id: marker for marker in array.markers}


def _xy(point):
    return np.array([point.x, point.y])


def _expected_points(geometry, state):
    """O, A, B, C from first principles, A also through the coupler."""
    theta2, theta4 = state.crank_angle, state.slider_angle
    a_crank = geometry.crank_length * np.array([math.cos(theta2), math.sin(theta2)])
    c_point = np.array([geometry.ground_length, 0.0])
    b_point = c_point + geometry.slider_offset * np.array([math.cos(theta4), math.sin(theta4)])
    theta3 = theta4 + geometry.branch_sign * 0.5 * math.pi
    a_coupler = b_point + state.coupler_length * np.array([math.cos(theta3), math.sin(theta3)])
    assert np.linalg.norm(a_crank - a_coupler) < 1e-12 * geometry.ground_length
    return np.zeros(2), a_crank, b_point, c_point


def _check_common(marker, frame_id):
    assert marker.header.frame_id == frame_id
    assert marker.ns == NAMESPACE
    assert marker.action == Marker.ADD
    assert marker.color.a > 0.0
    assert marker.pose.orientation.w == 1.0
    if marker.type in (Marker.LINE_LIST, Marker.LINE_STRIP):
        assert marker.scale.x > 0.0
    elif marker.type == Marker.TEXT_VIEW_FACING:
        assert marker.scale.z > 0.0
    else:
        assert marker.scale.x > 0.0 and marker.scale.y > 0.0 and marker.scale.z > 0.0
    assert marker.lifetime.sec == 0 and marker.lifetime.nanosec == 0


@pytest.mark.parametrize('geometry', GEOMETRIES, ids=str)
def test_static_markers(geometry):
    array = build_static_markers(geometry, 'world')
    assert isinstance(array, MarkerArray)
    assert len(array.markers) == 3
    assert tuple(marker.id for marker in array.markers) == STATIC_IDS
    for marker in array.markers:
        _check_common(marker, 'world')
    markers = _by_id(array)
    ground = markers[STATIC_IDS[0]]
    assert ground.type == Marker.LINE_LIST and len(ground.points) == 2
    assert np.allclose(_xy(ground.points[0]), [0.0, 0.0])
    assert np.allclose(_xy(ground.points[1]), [geometry.ground_length, 0.0])
    pivots = [markers[STATIC_IDS[1]], markers[STATIC_IDS[2]]]
    assert [pivot.type for pivot in pivots] == [Marker.CYLINDER] * 2
    assert np.allclose(_xy(pivots[0].pose.position), [0.0, 0.0])
    assert np.allclose(_xy(pivots[1].pose.position), [geometry.ground_length, 0.0])


@pytest.mark.parametrize('geometry', GEOMETRIES, ids=str)
def test_dynamic_markers_follow_the_state(geometry):
    tracker = MechanismMarkers(geometry, 'base_link')
    ids = [marker.id for marker in tracker.static.markers + tracker.dynamic.markers]
    assert len(ids) == len(set(ids)) == 9
    first = tracker.dynamic
    for index, angle in enumerate(np.linspace(-math.pi, math.pi, 97)):
        state = solve_state(geometry, float(angle), 15.0, 0.0)
        stamp_ns = 1_700_000_000_123_456_789 + index * 10_000_000
        array = tracker.update(state, stamp_ns)
        assert array is first  # updated in place, no new message per tick
        assert tuple(marker.id for marker in array.markers) == DYNAMIC_IDS
        o_point, a_point, b_point, c_point = _expected_points(geometry, state)
        markers = _by_id(array)
        crank, slider, coupler, joint_a, joint_b, label = (markers[i] for i in DYNAMIC_IDS)
        assert crank.type == Marker.LINE_LIST and slider.type == Marker.LINE_LIST
        assert coupler.type == Marker.ARROW
        assert joint_a.type == joint_b.type == Marker.SPHERE
        assert label.type == Marker.TEXT_VIEW_FACING
        pairs = [(crank.points[0], o_point), (crank.points[1], a_point),
                 (slider.points[0], c_point), (slider.points[1], b_point),
                 (coupler.points[0], b_point), (coupler.points[1], a_point),
                 (joint_a.pose.position, a_point), (joint_b.pose.position, b_point)]
        for point, expected in pairs:
            assert np.allclose(_xy(point), expected, rtol=0.0, atol=1e-15)
        for marker in array.markers:
            _check_common(marker, 'base_link')
            assert marker.header.stamp.sec == stamp_ns // 1_000_000_000
            assert marker.header.stamp.nanosec == stamp_ns % 1_000_000_000
            for point in marker.points:
                assert point.z == 0.0
        millimetres = float(label.text.split('=')[1].split()[0])
        assert millimetres == pytest.approx(state.coupler_length * 1e3, abs=6e-4)
        assert label.text.endswith(' mm')


def test_stamp_message_is_copied_and_list_form_accepted():
    geometry = GEOMETRIES[0]
    array = build_dynamic_markers(geometry, 'base_link')
    stamp = Time(sec=12, nanosec=34)
    update_dynamic_markers(array.markers, geometry, solve_state(geometry, 1.0), stamp)
    stamp.sec = 99
    assert all(marker.header.stamp.sec == 12 for marker in array.markers)
    assert all(marker.header.stamp.nanosec == 34 for marker in array.markers)


def test_mechanism_points_and_geometry_change():
    geometry = GEOMETRIES[0]
    state = solve_state(geometry, 0.0)
    points = mechanism_points(geometry, state)
    assert points.o == (0.0, 0.0) and points.c == (geometry.ground_length, 0.0)
    assert points.a == pytest.approx((geometry.crank_length, 0.0))
    # At theta2 = 0, |AB| is the shortest coupler length.
    assert math.dist(points.a, points.b) == pytest.approx(geometry.min_coupler_length)
    tracker = MechanismMarkers(geometry)
    other = GEOMETRIES[2]
    static = tracker.set_geometry(other)
    assert static is tracker.static
    assert static.markers[0].points[1].x == other.ground_length
    state = solve_state(other, 2.0)
    tracker.update(state, 0)
    assert _xy(tracker.dynamic.markers[0].points[1]) == pytest.approx(
        _expected_points(other, state)[1])


def test_delete_all():
    array = delete_all_markers('base_link')
    assert len(array.markers) == 1
    assert array.markers[0].action == Marker.DELETEALL
    assert array.markers[0].ns == NAMESPACE


def test_marker_colours_are_the_shared_ones():
    """The markers draw each part in its colour of iscm_ros.interface (as the URDF does)."""
    geometry = GEOMETRIES[0]
    markers = build_static_markers(geometry).markers + build_dynamic_markers(geometry).markers
    colours = {marker.id: (marker.color.r, marker.color.g, marker.color.b, marker.color.a)
               for marker in markers}
    assert colours[0] == pytest.approx(COLOURS['ground'])
    assert colours[1] == colours[2] == pytest.approx(COLOURS['pin'])
    parts = ('crank', 'slider', 'coupler', 'joint', 'joint', 'label')
    for marker_id, part in zip(DYNAMIC_IDS, parts, strict=True):
        assert colours[marker_id] == pytest.approx(COLOURS[part])  # ColorRGBA is float32

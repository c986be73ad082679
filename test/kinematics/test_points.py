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

"""The points and link directions of iscm_ros.kinematics.points against the loop closure."""

import math

from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.kinematics.points import mechanism_points
import pytest

GEOMETRIES = [Geometry(0.030, 0.010, 0.005, 'positive'), Geometry(0.030, 0.010, 0.005, 'negative'),
              Geometry(2.0, 0.5, 0.0001, 'positive'), Geometry(0.05, 0.04, 0.009, 'negative')]


@settings(max_examples=200, deadline=None)
@given(geometry=st.sampled_from(GEOMETRIES), crank_angle=st.floats(-math.pi, math.pi))
def test_points_close_the_loop(geometry, crank_angle):
    state = solve_state(geometry, crank_angle)
    points = mechanism_points(geometry, state)
    assert points.o == (0.0, 0.0) and points.c == (geometry.ground_length, 0.0)
    assert math.dist(points.o, points.a) == pytest.approx(geometry.crank_length)
    assert math.dist(points.c, points.b) == pytest.approx(geometry.slider_offset)
    assert math.dist(points.b, points.a) == pytest.approx(state.coupler_length)
    scale = geometry.ground_length + geometry.crank_length
    # B + L3 e = A with e the coupler direction, and e is perpendicular to the slider arm u.
    e, u = points.coupler_direction, points.slider_direction
    for axis in (0, 1):
        assert points.b[axis] + state.coupler_length * e[axis] == pytest.approx(
            points.a[axis], abs=1e-12 * scale)
    assert math.hypot(*e) == pytest.approx(1.0) and math.hypot(*u) == pytest.approx(1.0)
    assert e[0] * u[0] + e[1] * u[1] == pytest.approx(0.0, abs=1e-12)
    # theta3 = theta4 + s pi/2: e is u turned a quarter turn towards the branch side.
    assert u[0] * e[1] - u[1] * e[0] == pytest.approx(geometry.branch_sign)

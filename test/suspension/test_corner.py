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

"""Tests of the MacPherson corner (iscm_ros.suspension.corner) against independent solves."""

import dataclasses
import math

from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics import Geometry, loop_closure_residual, solve_state
from iscm_ros.kinematics.multibody import solve_numerical_array
from iscm_ros.suspension import corner as corner_module
from iscm_ros.suspension import (FAR_DISTANCE, HARDPOINT_NAMES, Hardpoints, MacPhersonCorner,
                                 STATE_FIELDS, SuspensionError, Travel)
import numpy as np
from pose_solver import PoseSolver, shipped_corner
import pytest

SHIPPED = shipped_corner()
TRAVEL = Travel(0.08, 0.08)
SLOW = settings(max_examples=30, deadline=None)


def perturbed(hardpoints, shifts, zero_offset=False):
    """Move each hardpoint by its (dy, dz); optionally put the ball joint on the strut axis."""
    points = {name: (getattr(hardpoints, name)[0] + dy, getattr(hardpoints, name)[1] + dz)
              for name, (dy, dz) in zip(HARDPOINT_NAMES, shifts)}
    if zero_offset:
        c, a = np.array(points['strut_top']), np.array(points['lower_ball_joint'])
        points['strut_bottom'] = tuple(c + 0.6 * (a - c))
    return Hardpoints(**points)


shift = st.tuples(st.floats(-0.03, 0.03), st.floats(-0.03, 0.03))
corners = st.builds(lambda shifts, zero, mirror: perturbed(
    SHIPPED.hardpoints.mirrored() if mirror else SHIPPED.hardpoints, shifts, zero),
    st.lists(shift, min_size=6, max_size=6), st.booleans(), st.booleans())


def as_dict(state):
    return state._asdict()


@SLOW
@given(corners, st.floats(-1.0, 1.0))
def test_outputs_equal_an_independent_pose_solve(hardpoints, fraction):
    """ISCM route == scipy solve of the knuckle's rigid-body constraints, any side, any offset."""
    corner = MacPhersonCorner(hardpoints, TRAVEL)
    low, high = corner.lower_arm_angle_range
    angle = high * fraction if fraction > 0 else -low * fraction
    state = corner.state(angle)
    solver = PoseSolver(hardpoints)
    pose = solver.at_arm_angle(angle)
    measured = solver.measure(pose)
    for name, value in measured.items():
        assert getattr(state, name) == pytest.approx(value, abs=1e-11), name
    # The same pose driven by wheel travel instead of the arm angle.
    by_travel = solver.at_wheel_travel(state.wheel_travel, guess=pose)
    np.testing.assert_allclose(by_travel, pose, atol=1e-10)


def _velocity_field(solver, angle, step=1e-6):
    """Knuckle point velocities per unit arm angle, by central differences of solved poses."""
    before, after = solver.at_arm_angle(angle - step), solver.at_arm_angle(angle + step)
    return {name: (solver.place(after, name) - solver.place(before, name)) / (2 * step)
            for name in ('lower_ball_joint', 'wheel_center', 'contact_patch', 'strut_bottom')}


@SLOW
@given(corners, st.floats(-1.0, 1.0))
def test_instant_center_is_the_pole_of_the_knuckle_velocity_field(hardpoints, fraction):
    corner = MacPhersonCorner(hardpoints, TRAVEL)
    low, high = corner.lower_arm_angle_range
    angle = 0.9 * (high * fraction if fraction > 0 else -low * fraction)
    state = corner.state(angle)
    center = np.array([state.instant_center_y, state.instant_center_z])
    assert np.linalg.norm(center - corner.points(angle).contact_patch) < FAR_DISTANCE
    solver = PoseSolver(hardpoints)
    pose = solver.at_arm_angle(angle)
    for name, velocity in _velocity_field(solver, angle).items():
        ray = solver.place(pose, name) - center
        cosine = np.dot(velocity, ray) / (np.linalg.norm(velocity) * np.linalg.norm(ray))
        assert abs(cosine) < 1e-7, name
    # roll centre: the line contact patch -> IC at the centreline y = 0
    patch = corner.points(angle).contact_patch
    crossing = patch[1] + (center[1] - patch[1]) * (0.0 - patch[0]) / (center[0] - patch[0])
    assert state.roll_center_height == pytest.approx(crossing - patch[1], abs=1e-9)


@SLOW
@given(corners, st.floats(-0.95, 0.95))
def test_motion_ratio_and_camber_gain_equal_finite_differences(hardpoints, fraction):
    corner = MacPhersonCorner(hardpoints, TRAVEL)
    travel = fraction * 0.08
    step = 1e-5
    state = corner.state_at_wheel_travel(travel)
    solver = PoseSolver(hardpoints)
    below = solver.measure(solver.at_wheel_travel(travel - step))
    above = solver.measure(solver.at_wheel_travel(travel + step))
    motion_ratio = -(above['strut_length'] - below['strut_length']) / (2 * step)
    camber_gain = (above['camber_angle'] - below['camber_angle']) / (2 * step)
    assert state.motion_ratio == pytest.approx(motion_ratio, abs=1e-7)
    assert state.camber_gain == pytest.approx(camber_gain, abs=1e-6)


def test_the_iscm_mapping_is_the_kinematics_closed_form_in_a_rotated_frame():
    """Transform the hardpoints into the ISCM frame (O origin, C on +x): solve_state agrees."""
    corner = SHIPPED
    geometry = Geometry(corner.ground_length, corner.crank_length, corner.slider_offset,
                        corner.assembly_branch)
    o = np.array(corner.hardpoints.lower_arm_inboard)
    c = np.array(corner.hardpoints.strut_top)
    phi = math.atan2(*(c - o)[::-1])
    to_iscm = np.array([[math.cos(phi), math.sin(phi)], [-math.sin(phi), math.cos(phi)]])
    np.testing.assert_allclose(to_iscm @ (c - o), [geometry.ground_length, 0.0], atol=1e-15)
    strut_top = np.array(corner.hardpoints.strut_top)
    extra = []
    for angle in np.linspace(*corner.lower_arm_angle_range, 7):
        points = corner.points(float(angle))
        a = to_iscm @ (np.array(points.lower_ball_joint) - o)
        theta2 = math.atan2(a[1], a[0])
        assert theta2 == pytest.approx(corner.design_crank_angle + angle, abs=1e-14)
        iscm = solve_state(geometry, theta2, 1.0)
        axis = to_iscm @ (np.array(points.strut_bottom) - strut_top)
        coupler_direction = iscm.slider_angle + geometry.branch_sign * math.pi / 2
        assert math.cos(math.atan2(axis[1], axis[0]) - coupler_direction) == pytest.approx(
            1.0, abs=1e-14)
        # strut_length - L3 is a constant of the knuckle
        extra.append(corner.state(float(angle)).strut_length - iscm.coupler_length)
    np.testing.assert_allclose(extra, extra[0], atol=1e-14)
    rates = solve_state(geometry, corner.design_crank_angle + 0.05, 1.0)
    step = 1e-6
    lengths = [corner.state(0.05 + h).strut_length for h in (-step, step)]
    slope = (lengths[1] - lengths[0]) / (2 * step)
    assert slope == pytest.approx(rates.coupler_velocity, abs=1e-8)


def test_left_and_right_corners_mirror_each_other():
    right = MacPhersonCorner(SHIPPED.hardpoints.mirrored(), TRAVEL)
    assert right.hardpoints.side == 'right' and SHIPPED.hardpoints.side == 'left'
    assert right.lower_arm_angle_range == SHIPPED.lower_arm_angle_range
    angles = np.linspace(*SHIPPED.lower_arm_angle_range, 41)
    left_states, right_states = SHIPPED.states(angles), right.states(angles)
    for name in STATE_FIELDS:
        expected = -left_states[name] if name == 'instant_center_y' else left_states[name]
        np.testing.assert_allclose(right_states[name], expected, rtol=0, atol=1e-13,
                                   err_msg=name)
    # and the right corner agrees with a pose solve in its own (vehicle) axes
    solver = PoseSolver(right.hardpoints)
    state = right.state(0.1)
    for name, value in solver.measure(solver.at_arm_angle(0.1)).items():
        assert getattr(state, name) == pytest.approx(value, abs=1e-11), name
    assert state.instant_center_y > 0.0 > SHIPPED.state(0.1).instant_center_y


def test_zero_offset_strut_ball_joint_on_the_axis():
    """The textbook case: strut_bottom on the line strut_top -> lower_ball_joint."""
    hardpoints = perturbed(SHIPPED.hardpoints, [(0.0, 0.0)] * 6, zero_offset=True)
    corner = MacPhersonCorner(hardpoints, TRAVEL)
    assert corner.slider_offset < 1e-15
    Geometry(corner.ground_length, corner.crank_length, 0.0)  # the ISCM accepts L4 = 0
    solver = PoseSolver(hardpoints)
    for angle in np.linspace(*corner.lower_arm_angle_range, 9):
        state = corner.state(float(angle))
        for name, value in solver.measure(solver.at_arm_angle(float(angle))).items():
            assert getattr(state, name) == pytest.approx(value, abs=1e-11), name
        # with the ball joint on the strut axis the kingpin line is the strut axis
        assert state.kingpin_inclination == pytest.approx(
            math.atan2(corner.points(float(angle)).strut_bottom[0] - hardpoints.strut_top[0],
                       hardpoints.strut_top[1] - corner.points(float(angle)).strut_bottom[1]),
            abs=1e-12)


def _parallel_corner():
    """Lower arm perpendicular to the strut axis at design: the IC is at infinity."""
    base = SHIPPED.hardpoints
    a, c = np.array(base.lower_ball_joint), np.array(base.strut_top)
    axis = (a - c) / np.linalg.norm(a - c)  # zero offset: the strut axis is C -> A
    normal = np.array([axis[1], -axis[0]])
    inboard = a - 0.446 * normal * np.sign(normal[0])
    return Hardpoints(tuple(inboard), base.lower_ball_joint, base.strut_top,
                      tuple(c + 0.6 * (a - c)), base.wheel_center, base.contact_patch)


def test_parallel_lines_give_a_finite_far_instant_center_and_a_continuous_roll_center():
    corner = MacPhersonCorner(_parallel_corner(), Travel(0.05, 0.05))
    state = corner.state(0.0)
    assert all(math.isfinite(value) for value in state)
    center = np.array([state.instant_center_y, state.instant_center_z])
    patch = np.array(corner.points(0.0).contact_patch)
    assert np.linalg.norm(center - patch) == pytest.approx(FAR_DISTANCE, rel=1e-12)
    # exactly parallel (a zero weight, which rounding rarely gives): on the inboard side
    far_y, far_z = corner_module._far_point(patch[0], patch[1], -0.3, 0.1, 0.0)
    assert math.hypot(far_y - patch[0], far_z - patch[1]) == pytest.approx(FAR_DISTANCE)
    assert far_y < patch[0]
    assert corner_module._far_point(patch[0], patch[1], 0.0, 0.0, 0.0) == (patch[0], patch[1])
    # roll centre height: the limit of the finite construction from both sides
    for step in (1e-7, -1e-7):
        near = corner.state(step)
        assert near.roll_center_height == pytest.approx(state.roll_center_height, abs=1e-6)
    # the line contact patch -> reported IC runs parallel to the lower arm
    arm = np.subtract(corner.hardpoints.lower_ball_joint, corner.hardpoints.lower_arm_inboard)
    ray = center - patch
    assert abs(arm[0] * ray[1] - arm[1] * ray[0]) / (np.linalg.norm(arm) * FAR_DISTANCE) < 1e-12
    arrays = corner.states(np.array([-1e-7, 0.0, 1e-7]))
    assert all(np.all(np.isfinite(values)) for values in arrays.values())
    assert arrays['roll_center_height'][1] == pytest.approx(state.roll_center_height, abs=1e-12)


def test_inverse_paths_round_trip_and_numpy_equals_scalar():
    corner = SHIPPED
    angles = np.linspace(*corner.lower_arm_angle_range, 201)
    forward = corner.states(angles)
    by_travel = corner.states_at_wheel_travel(forward['wheel_travel'])
    by_strut = corner.states_at_strut_length(forward['strut_length'])
    np.testing.assert_allclose(by_travel['lower_arm_angle'], angles, atol=1e-13)
    np.testing.assert_allclose(by_strut['lower_arm_angle'], angles, atol=1e-12)
    np.testing.assert_allclose(by_strut['strut_length'], forward['strut_length'], atol=1e-14)
    for index in range(0, 201, 20):
        scalar = as_dict(corner.state(float(angles[index])))
        travel = corner.state_at_wheel_travel(float(forward['wheel_travel'][index]))
        strut = corner.state_at_strut_length(float(forward['strut_length'][index]))
        for name in STATE_FIELDS:
            assert forward[name][index] == pytest.approx(scalar[name], abs=1e-14), name
        assert travel.wheel_travel == pytest.approx(forward['wheel_travel'][index], abs=1e-15)
        assert strut.strut_length == pytest.approx(forward['strut_length'][index], abs=1e-15)
    assert corner.state_at_wheel_travel(0.08).wheel_travel == pytest.approx(0.08, abs=1e-15)
    assert corner.state_at_wheel_travel(-0.08).wheel_travel == pytest.approx(-0.08, abs=1e-15)


def test_design_state_and_signs_of_the_shipped_corner():
    state = SHIPPED.state(0.0)
    assert state.wheel_travel == 0.0 and state.lower_arm_angle == 0.0
    assert abs(state.track_change) < 1e-15
    assert -1.0 < math.degrees(state.camber_angle) < -0.5
    assert 12.0 < math.degrees(state.kingpin_inclination) < 14.0
    assert 0.01 < state.scrub_radius < 0.05
    assert 0.0 < state.roll_center_height < 0.15
    bump = SHIPPED.state_at_wheel_travel(0.05)
    assert bump.strut_length < state.strut_length  # shortens in bump
    assert bump.lower_arm_angle > 0.0  # the outer end rises
    assert bump.camber_angle < state.camber_angle  # negative camber gain
    assert state.motion_ratio > 0.0


@pytest.mark.parametrize('call, value', [('state', 0.5), ('state_at_wheel_travel', 0.0801),
                                         ('state_at_strut_length', 0.6),
                                         ('states', [0.0, -0.5]),
                                         ('states_at_wheel_travel', [0.2]),
                                         ('states_at_strut_length', [0.1])])
def test_inputs_outside_the_travel_range_are_refused(call, value):
    with pytest.raises(SuspensionError, match='outside the travel range'):
        getattr(SHIPPED, call)(value)


def test_numpy_paths_keep_the_shape():
    grid = np.zeros((3, 4))
    assert SHIPPED.states(grid)['camber_angle'].shape == (3, 4)
    assert SHIPPED.states_at_wheel_travel(grid)['strut_length'].shape == (3, 4)


def test_points_of_the_design_are_the_hardpoints():
    points = SHIPPED.points(0.0)
    for name in HARDPOINT_NAMES:
        np.testing.assert_allclose(getattr(points, name), getattr(SHIPPED.hardpoints, name),
                                   atol=1e-15)
    assert dataclasses.is_dataclass(SHIPPED.hardpoints)


@pytest.mark.parametrize('branch', ['positive', 'negative'])
def test_the_iscm_with_zero_offset_equals_the_multibody_model(branch):
    """slider_offset = 0 (issue 10): B = C; closed form and multibody solver still agree."""
    geometry = Geometry(0.030, 0.010, 0.0, branch)
    states = solve_numerical_array(geometry, np.linspace(-math.pi, math.pi, 25), 15.0, 40.0)
    for index, angle in enumerate(np.linspace(-math.pi, math.pi, 25)):
        state = solve_state(geometry, float(angle), 15.0, 40.0)
        assert loop_closure_residual(geometry, state) < 1e-15
        assert state.coupler_length == pytest.approx(
            math.hypot(0.010 * math.cos(angle) - 0.030, 0.010 * math.sin(angle)), rel=1e-14)
        for name in ('coupler_length', 'coupler_velocity', 'coupler_acceleration',
                     'slider_angular_velocity', 'slider_angular_acceleration'):
            assert getattr(state, name) == pytest.approx(states[name][index], rel=1e-9,
                                                         abs=1e-12), name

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
Tests of the ISCM limit positions (iscm_ros.kinematics.limits) against brute force.

The true extremes are checked against a fine crank grid evaluated with the
vectorised closed form; the paper's Eq. 22-26 "limit positions" against the
paper's printed values (19.58 mm, 39.58 mm) and against the closed form at
their crank angles, where they are real configurations but not extremes.
"""

import math

from helpers import angle_difference
from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics import (ASSEMBLY_BRANCHES, Extreme, Geometry, limit_positions,
                                 solve_state, solve_states, TWO_PI, wrap_angle)
import numpy as np
import pytest

EPS = np.finfo(float).eps
MM = 1e-3
DEG = math.pi / 180.0
GRID_POINTS = 2 ** 16
STEP = TWO_PI / GRID_POINTS
#: w4 at a slider extreme, for w2 = 1 rad/s (the brief's 1e-9).
PARALLEL_TOLERANCE = 1e-9


def paper_geometry(branch='positive'):
    """Return the paper's ISCM: L1 = 30 mm, L2 = 10 mm, L4 = 5 mm."""
    return Geometry(30 * MM, 10 * MM, 5 * MM, branch)


@st.composite
def geometry_lengths(draw, long_crank=None):
    """
    (L1, L2, L4): ground in [1e-3, 10] m, crank and offset as fractions.

    ``long_crank`` None draws L2 < L1 and L2 > L1 alike; True / False forces one.
    """
    ground = draw(st.floats(1e-3, 10.0))
    if long_crank is None:
        long_crank = draw(st.booleans())
    ratio = draw(st.floats(1.01, 10.0) if long_crank else st.floats(0.01, 0.99))
    crank = ground * ratio
    return ground, crank, draw(st.floats(0.01, 0.99)) * abs(ground - crank)


def crank_grid(phase):
    """One revolution of crank angles, GRID_POINTS steps from ``phase``, closed."""
    return phase + STEP * np.arange(GRID_POINTS + 1)


def curvature_bound(values):
    """Bound |f''| over the grid by its second differences [units / rad^2]."""
    return float(np.max(np.abs(np.diff(values, 2)))) / STEP ** 2


def check_extreme(extreme, grid_angles, values, kind, angular=False):
    """
    Compare a reported extreme with the grid's.

    The true extreme lies within STEP / 2 of a grid point, so the grid's
    extreme is worse by at most f''max (STEP / 2)^2 / 2, plus rounding.
    """
    index = int(np.argmin(values) if kind == 'min' else np.argmax(values))
    grid_value = values[index]
    if angular:
        # Bring the reported (wrapped) angle next to the unwrapped grid values.
        reported = grid_value + angle_difference(extreme.value, grid_value)
    else:
        reported = extreme.value
    rounding = 64 * EPS * max(1.0 if angular else 0.0, float(np.max(np.abs(values))))
    slack = curvature_bound(values) * STEP ** 2 / 8 + rounding
    beyond = (reported - grid_value) if kind == 'max' else (grid_value - reported)
    assert -rounding <= beyond <= slack
    assert abs(angle_difference(extreme.crank_angle, grid_angles[index])) <= STEP
    assert -math.pi < extreme.crank_angle <= math.pi
    return beyond


def check_limits_against_grid(geometry, phase):
    limits = limit_positions(geometry)
    angles = crank_grid(phase)
    states = solve_states(geometry, angles, 1.0)
    coupler = states['coupler_length']
    check_extreme(limits.min_coupler_length, angles, coupler, 'min')
    check_extreme(limits.max_coupler_length, angles, coupler, 'max')
    for extreme in (limits.min_coupler_length, limits.max_coupler_length):
        assert solve_state(geometry, extreme.crank_angle).coupler_length == pytest.approx(
            extreme.value, rel=1e-12)
    theta4 = np.unwrap(states['slider_angle'])
    turn = theta4[-1] - theta4[0]
    if geometry.crank_length > geometry.ground_length:
        # The slider turns a full revolution with the crank: no extremes.
        assert limits.min_slider_angle is None and limits.max_slider_angle is None
        assert abs(abs(turn) - TWO_PI) < 1e-9
        return limits
    assert abs(turn) < 1e-9  # it oscillates
    assert theta4.max() - theta4.min() < math.pi
    check_extreme(limits.min_slider_angle, angles, theta4, 'min', angular=True)
    check_extreme(limits.max_slider_angle, angles, theta4, 'max', angular=True)
    for extreme, sign in ((limits.min_slider_angle, 1.0), (limits.max_slider_angle, -1.0)):
        state = solve_state(geometry, extreme.crank_angle, 1.0, 0.0)
        assert abs(state.slider_angular_velocity) <= PARALLEL_TOLERANCE
        assert sign * state.slider_angular_acceleration > 0.0
        # (The reported crank angle went through wrap_angle, which may move it an ulp.)
        assert state.slider_angle == pytest.approx(extreme.value, abs=1e-13)
        # Geometrically: the crank is parallel to the slider arm there.
        cross = math.sin(extreme.crank_angle - state.slider_angle)
        assert abs(cross) < 1e-9
    return limits


@pytest.mark.parametrize('branch', ASSEMBLY_BRANCHES)
def test_paper_geometry_limits_match_brute_force(branch):
    limits = check_limits_against_grid(paper_geometry(branch), 0.123)
    # theta4 spans about 80..120 deg on the paper's branch (Fig. 7(a)).
    if branch == 'positive':
        assert 80.0 < math.degrees(limits.min_slider_angle.value) < 81.0
        assert 119.5 < math.degrees(limits.max_slider_angle.value) < 120.5


@settings(max_examples=150, deadline=None)
@given(geometry_lengths(), st.sampled_from(ASSEMBLY_BRANCHES), st.floats(-math.pi, math.pi))
def test_random_limits_match_brute_force(lengths, branch, phase):
    check_limits_against_grid(Geometry(*lengths, branch), phase)


@settings(max_examples=40, deadline=None)
@given(geometry_lengths(long_crank=True), st.sampled_from(ASSEMBLY_BRANCHES))
def test_long_crank_turns_the_slider_fully(lengths, branch):
    limits = check_limits_against_grid(Geometry(*lengths, branch), 0.0)
    assert limits.min_slider_angle is None
    assert limits.max_slider_angle is None
    assert limits.paper_min_coupler_length is None  # Eq. 26 would give L3 < 0


def test_slider_extremes_are_not_a_trivial_none():
    """The check above can fail: an ordinary geometry has both slider extremes."""
    limits = limit_positions(Geometry(1.0, 0.5, 0.2))
    assert isinstance(limits.min_slider_angle, Extreme)
    assert isinstance(limits.max_slider_angle, Extreme)


# --------------------------------------------------------------------------
# The paper's limit positions (Eq. 22-26)
# --------------------------------------------------------------------------

def test_paper_values_for_the_paper_case():
    limits = limit_positions(paper_geometry())
    alpha = math.asin(5 / 30)
    assert abs(math.degrees(alpha) - 9.594) < 5e-4
    # The paper: "L3min ~ 19.58 mm and L3max ~ 39.58 mm" (Eq. 26, Fig. 8).
    assert abs(limits.paper_min_coupler_length.value - 19.58 * MM) < 0.005 * MM
    assert abs(limits.paper_max_coupler_length.value - 39.58 * MM) < 0.005 * MM
    assert limits.paper_min_coupler_length.crank_angle == pytest.approx(alpha, abs=1e-15)
    # phi = alpha + 180 deg = 189.594 deg, wrapped to -170.406 deg.
    phi = limits.paper_max_coupler_length.crank_angle
    assert phi == pytest.approx(wrap_angle(alpha + math.pi), abs=1e-15)
    assert abs(math.degrees(phi) - (-170.406)) < 5e-4
    # Mirrored on the negative branch.
    mirrored = limit_positions(paper_geometry('negative'))
    assert mirrored.paper_min_coupler_length.crank_angle == pytest.approx(-alpha, abs=1e-15)
    assert mirrored.paper_max_coupler_length.crank_angle == pytest.approx(
        wrap_angle(-alpha - math.pi), abs=1e-15)
    assert mirrored.paper_min_coupler_length.value == limits.paper_min_coupler_length.value
    assert mirrored.paper_max_coupler_length.value == limits.paper_max_coupler_length.value


def check_paper_positions_are_real_configurations(geometry):
    """At alpha and phi the closed form gives exactly the paper's lengths."""
    limits = limit_positions(geometry)
    ground, crank, offset = (geometry.ground_length, geometry.crank_length,
                             geometry.slider_offset)
    if offset >= ground:
        assert limits.paper_min_coupler_length is None
        assert limits.paper_max_coupler_length is None
        return
    tangent = math.sqrt(ground ** 2 - offset ** 2)
    maximum = limits.paper_max_coupler_length
    assert maximum.value == pytest.approx(tangent + crank, rel=1e-15)
    state = solve_state(geometry, maximum.crank_angle)
    # Rounding: L3 = sqrt(R^2 - L4^2) loses ~eps R^2 / L3 to the cancellation.
    tolerance = 16 * EPS * (ground + crank) ** 2 / state.coupler_length
    assert abs(state.coupler_length - maximum.value) <= tolerance
    # Fig. 5(b): O lies on the coupler line between A and B, |OB| = L3 - L2.
    check_collinear(geometry, state, expected_ob=maximum.value - crank)
    assert maximum.value < geometry.max_coupler_length  # not the extreme
    alpha = geometry.branch_sign * math.asin(offset / ground)
    state = solve_state(geometry, alpha)
    if tangent > crank:
        minimum = limits.paper_min_coupler_length
        assert minimum.crank_angle == alpha
        assert minimum.value == pytest.approx(tangent - crank, rel=1e-15)
        tolerance = 16 * EPS * (ground + crank) ** 2 / state.coupler_length
        assert abs(state.coupler_length - minimum.value) <= tolerance
        # Fig. 5(a): A lies on the coupler line between O and B, |OB| = L2 + L3.
        check_collinear(geometry, state, expected_ob=crank + minimum.value)
        assert minimum.value > geometry.min_coupler_length  # not the extreme
    else:
        # Eq. 26 would give L3min = tangent - L2 <= 0; the mechanism has |tangent - L2|.
        assert limits.paper_min_coupler_length is None
        tolerance = 16 * EPS * (ground + crank) ** 2 / state.coupler_length
        assert abs(state.coupler_length - (crank - tangent)) <= tolerance


def check_collinear(geometry, state, expected_ob):
    """O, A and B on one line (the coupler's), with |OB| as given."""
    theta4 = state.slider_angle
    b_point = np.array([geometry.ground_length, 0.0]) + geometry.slider_offset * np.array(
        [math.cos(theta4), math.sin(theta4)])
    a_point = geometry.crank_length * np.array(
        [math.cos(state.crank_angle), math.sin(state.crank_angle)])
    scale = geometry.ground_length + geometry.crank_length
    coupler_direction = (a_point - b_point) / state.coupler_length
    cross = coupler_direction[0] * b_point[1] - coupler_direction[1] * b_point[0]
    assert abs(cross) < 1e-12 * scale  # O is on the line through A and B
    assert float(np.hypot(*b_point)) == pytest.approx(expected_ob, rel=1e-10, abs=1e-14)


@pytest.mark.parametrize('branch', ASSEMBLY_BRANCHES)
def test_paper_positions_are_real_configurations_paper_case(branch):
    geometry = paper_geometry(branch)
    check_paper_positions_are_real_configurations(geometry)
    limits = limit_positions(geometry)
    for extreme in (limits.paper_min_coupler_length, limits.paper_max_coupler_length):
        assert solve_state(geometry, extreme.crank_angle).coupler_length == pytest.approx(
            extreme.value, rel=1e-13)
    # The true extremes beat them, at theta2 = 0 and pi.
    assert limits.min_coupler_length.value < 19.58 * MM
    assert limits.max_coupler_length.value > 39.58 * MM
    assert limits.min_coupler_length.crank_angle == 0.0
    assert limits.max_coupler_length.crank_angle == math.pi


@settings(max_examples=300, deadline=None)
@given(geometry_lengths(), st.sampled_from(ASSEMBLY_BRANCHES))
def test_paper_positions_are_real_configurations_random(lengths, branch):
    check_paper_positions_are_real_configurations(Geometry(*lengths, branch))

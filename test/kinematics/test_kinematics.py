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
Tests of the closed-form ISCM kinematics (iscm_ros.kinematics.closed_form).

Reference: Silva et al., "Modelling an Inverted Slider Crank Mechanism
considering Kinematic Analysis and Multibody Aspects", DINAME 2013.  The only
hard-coded results are the paper's published numbers; everything else is
checked against an independent computation (finite differences, a numerical
root finder, geometry) or against a rounding bound derived in a comment.
"""

import math

from helpers import angle_difference
from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics import (ASSEMBLY_BRANCHES, crank_motion, Geometry, loop_closure_residual,
                                 MechanismState, solve_state, solve_states, STATE_FIELDS, TWO_PI,
                                 wrap_angle)
import numpy as np
import pytest
from scipy import optimize

EPS = np.finfo(float).eps
MM = 1e-3
DEG = math.pi / 180.0

#: The paper's geometry (Sec. "Multibody Model"): L1 = 3 cm, L2 = 1 cm, L4 = 0.5 cm.
PAPER = {'ground_length': 30 * MM, 'crank_length': 10 * MM, 'slider_offset': 5 * MM}
#: The paper's crank speed (Sec. "Multibody Model"): w2 = 15 rad/s.
PAPER_OMEGA2 = 15.0


def paper_geometry(branch='positive'):
    return Geometry(assembly_branch=branch, **PAPER)


# --------------------------------------------------------------------------
# Strategies
# --------------------------------------------------------------------------

@st.composite
def geometry_lengths(draw, crank_ratio=(0.01, 0.99), long_crank_ratio=(1.01, 10.0),
                     offset_fraction=(0.01, 0.99)):
    """
    (L1, L2, L4): ground in [1e-3, 10] m, crank and offset as fractions.

    The crank is a fraction of the ground (or, in about half the cases, longer
    than the ground, L2 > L1) and the offset a fraction of |L1 - L2|, so every
    draw is a geometry that turns fully.
    """
    ground = draw(st.floats(1e-3, 10.0))
    if draw(st.booleans()):
        ratio = draw(st.floats(*crank_ratio))
    else:
        ratio = draw(st.floats(*long_crank_ratio))
    crank = ground * ratio
    offset = draw(st.floats(*offset_fraction)) * abs(ground - crank)
    return ground, crank, offset


@st.composite
def geometries(draw, **kwargs):
    ground, crank, offset = draw(geometry_lengths(**kwargs))
    return Geometry(ground, crank, offset, draw(st.sampled_from(ASSEMBLY_BRANCHES)))


crank_angles = st.floats(-1e3, 1e3)
crank_velocities = st.floats(-1e3, 1e3)
crank_accelerations = st.floats(-1e5, 1e5)
crank_states = st.tuples(crank_angles, crank_velocities, crank_accelerations)
seeds = st.integers(0, 2 ** 32 - 1)


def both_branches(lengths):
    return [Geometry(*lengths, branch) for branch in ASSEMBLY_BRANCHES]


def ulp_angle(angle):
    """
    Upper bound on |wrap_angle(angle) - (angle mod 2 pi)| [rad].

    wrap_angle computes pi - (pi - angle) % TWO_PI: one rounding of
    pi - angle (ulp(angle) / 2 + ulp(pi) / 2), an exact fmod, one rounding in
    the sign fix-up and in the final subtraction (ulp(2 pi) each), and the
    representation error of TWO_PI (|TWO_PI - 2 pi| < 2.5e-16) times the
    number k of turns removed.
    """
    turns = abs(angle) / TWO_PI + 1.0
    return 2.0 * math.ulp(abs(angle)) + 4.0 * math.ulp(TWO_PI) + turns * 2.5e-16


# --------------------------------------------------------------------------
# The paper's worked example (Sec. "Multibody Model")
# --------------------------------------------------------------------------

@pytest.mark.parametrize('branch, theta4_deg', [('positive', 84.88), ('negative', -119.17)])
def test_paper_worked_example(branch, theta4_deg):
    geometry = paper_geometry(branch)
    state = solve_state(geometry, 45.0 * DEG)
    # The paper prints two decimals: theta4 = 84.88 deg, -119.17 deg.
    assert abs(math.degrees(state.slider_angle) - theta4_deg) < 0.01
    # "the length of the coupler link (link 3) around +/- 2.34 cm".
    assert 23.4 * MM <= state.coupler_length <= 23.5 * MM
    # L3 is the tangent from A to the circle of radius L4 about C.
    crank_tip = geometry.crank_length * np.array([math.cos(45 * DEG), math.sin(45 * DEG)])
    r_squared = float(np.sum((crank_tip - [geometry.ground_length, 0.0]) ** 2))
    assert state.coupler_length == pytest.approx(
        math.sqrt(r_squared - geometry.slider_offset ** 2), rel=4 * EPS)


def test_paper_theta4_range():
    """The paper's Fig. 7(a): theta4 varies from about 80 deg to 120 deg."""
    theta4 = solve_states(paper_geometry(), np.linspace(-math.pi, math.pi, 20001))[
        'slider_angle']
    assert 79.5 < math.degrees(theta4.min()) < 81.0
    assert 119.5 < math.degrees(theta4.max()) < 120.5


# --------------------------------------------------------------------------
# Position invariants over random geometries and states
# --------------------------------------------------------------------------

def residual_bound(geometry, state, crank_angle):
    """
    Bound the rounding of loop_closure_residual [m].

    The closed form and the residual each take a few dozen roundings of
    quantities no larger than L1 + L2 + L3 + L4 (R <= L1 + L2, |u| ~ 1, and
    L3 errors from the cancellation in R^2 - L4^2 only move A_recon radially by
    L3 dL3 / R ~ eps R); 64 eps of that sum is generous.  In addition the
    residual rebuilds A from the *wrapped* crank angle while solve_state used
    the raw one, which moves A by L2 * ulp_angle(theta2).
    """
    scale = (geometry.ground_length + geometry.crank_length + geometry.slider_offset
             + state.coupler_length)
    return 64 * EPS * scale + geometry.crank_length * ulp_angle(crank_angle)


def check_positions(geometry, crank_angle, crank_velocity, crank_acceleration):
    state = solve_state(geometry, crank_angle, crank_velocity, crank_acceleration)
    assert isinstance(state, MechanismState)
    assert all(math.isfinite(value) for value in state)
    assert state.coupler_length > 0.0
    for angle in (state.crank_angle, state.slider_angle):
        assert -math.pi < angle <= math.pi
    residual = loop_closure_residual(geometry, state)
    assert residual <= residual_bound(geometry, state, crank_angle)
    # Perpendicularity of coupler and slider arm: (A - B) . (B - C) = 0, evaluated as
    # (d - L4 u) . L4 u with d = A - C.  d is a difference of points of size L1 + L2
    # (rounding ~ eps (L1 + L2)), theta4 is off by a few ulp (moving d.u by
    # ~ eps pi L3 <= eps pi (L1 + L2)), and the dot product adds ~ eps R L4:
    # 64 eps L4 (L1 + L2 + L4) covers them all with a wide margin.
    a_point = geometry.crank_length * np.array([math.cos(crank_angle), math.sin(crank_angle)])
    c_point = np.array([geometry.ground_length, 0.0])
    arm = geometry.slider_offset * np.array(
        [math.cos(state.slider_angle), math.sin(state.slider_angle)])
    perpendicularity = float(np.dot(a_point - c_point - arm, arm))
    assert abs(perpendicularity) <= 64 * EPS * geometry.slider_offset * (
        geometry.ground_length + geometry.crank_length + geometry.slider_offset)
    b_point = c_point + arm
    # The coupler points from B to A along s n, n = (-sin th4, cos th4).
    normal = np.array([-math.sin(state.slider_angle), math.cos(state.slider_angle)])
    assert geometry.branch_sign * np.dot(a_point - b_point, normal) > 0.0
    return residual


@settings(max_examples=1500, deadline=None)
@given(geometry_lengths(), st.lists(crank_states, min_size=1, max_size=8))
def test_positions_random(lengths, states):
    for geometry in both_branches(lengths):
        for crank_angle, crank_velocity, crank_acceleration in states:
            check_positions(geometry, crank_angle, crank_velocity, crank_acceleration)


def test_positions_sweep_loop_closure_within_1e_12_of_ground():
    """
    Seeded sweep: 2000 geometries x 50 states, residual < 1e-12 L1.

    This bound is tight only through loop_closure_residual rebuilding A from
    the *wrapped* crank angle: for |theta2| <= 1e3 the wrap is off by up to
    ~1e-13 rad (measured 6.6e-14), i.e. L2 * 1e-13 <= 1e-12 L1 for L2 <= 10 L1,
    the largest ratio drawn here.  The closed form itself closes the loop to
    ~5e-15 L1 (residual evaluated with the raw angle).
    """
    rng = np.random.default_rng(20130217)
    worst = 0.0
    for index in range(2000):
        ground = 10.0 ** rng.uniform(-3.0, 1.0)
        ratio = rng.uniform(0.01, 0.99) if index % 2 else rng.uniform(1.01, 10.0)
        crank = ground * ratio
        lengths = (ground, crank, rng.uniform(0.01, 0.99) * abs(ground - crank))
        for geometry in both_branches(lengths):
            for crank_angle in rng.uniform(-1e3, 1e3, 25):
                state = solve_state(geometry, float(crank_angle), 1.0, 1.0)
                worst = max(worst, loop_closure_residual(geometry, state) / ground)
    assert worst < 1e-12


# --------------------------------------------------------------------------
# Velocities and accelerations vs finite differences in time
# --------------------------------------------------------------------------

#: 8th-order central differences, offsets -4..4.
FD1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
FD2 = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])
FD_OFFSETS = np.arange(-4, 5)
#: Step = (time to the nearest complex singularity) / FD_RATIO.
FD_RATIO = 24.0


def singularity_distance(geometry):
    """
    Distance rho from the real theta2 axis to the nearest singularity of the positions.

    L3 = sqrt(R^2 - L4^2) and u(theta2) are analytic in theta2 except where
    R^2 = L4^2 (a square-root branch point) or R^2 = 0; with
    R^2 = L1^2 + L2^2 - 2 L1 L2 cos theta2 the nearer one is at
    cos theta2 = 1 + L3min^2 / (2 L1 L2), i.e. Im theta2 = +/- rho with
    rho = acosh(1 + L3min^2 / (2 L1 L2)).
    """
    ground, crank = geometry.ground_length, geometry.crank_length
    return math.acosh(1.0 + geometry.min_coupler_length ** 2 / (2.0 * ground * crank))


def fd_step(geometry, crank_velocity, crank_acceleration):
    """
    Time step h with theta2(t) within rho of theta2(0) for |t| <= FD_RATIO h.

    |theta2(t) - theta2(0)| <= |w2| T + |a2| T^2 / 2 = rho at the T below
    (the root of that quadratic, in the form without cancellation), so the
    positions are analytic in time on the disc |t| < T.
    """
    rho = singularity_distance(geometry)
    speed, accel = abs(crank_velocity), abs(crank_acceleration)
    horizon = 2.0 * rho / (speed + math.sqrt(speed * speed + 2.0 * accel * rho))
    return horizon / FD_RATIO


def positions_in_time(geometry, crank_angle, crank_velocity, crank_acceleration, step):
    theta2 = [crank_motion(crank_angle, crank_velocity, crank_acceleration, k * step)[0]
              for k in FD_OFFSETS]
    positions = solve_states(geometry, np.array(theta2))
    return np.unwrap(positions['slider_angle']), positions['coupler_length']


def fd_errors(geometry, crank_angle, crank_velocity, crank_acceleration):
    """
    Errors of the analytic rates vs FD, each relative to the field's amplitude.

    The amplitude is max |field| over a revolution at the same (w2, a2).  With
    the step above, Cauchy's estimate on the disc of radius T = FD_RATIO h
    bounds the truncation error of the 8th-order stencils by about
    9!/630 (1/FD_RATIO)^8 ~ 5e-9 (first derivative) and 10!/3150 (1/24)^8 ~
    1e-8 (second) of the field's scale; rounding adds ~2 eps FD_RATIO (first)
    and ~6 eps FD_RATIO^2 (second) of it, plus the noise of theta2(t) itself
    (ulp(theta2) / (w2 h) ~ 1e-12 relative).  The tolerance used, 1e-6 of
    the amplitude for velocities and accelerations alike, leaves a margin of
    ~100x over these estimates (measured worst: 1e-8 for w4, 2e-9 for a4),
    while any wrong term (O(1) of the field) still fails.
    """
    step = fd_step(geometry, crank_velocity, crank_acceleration)
    theta4, coupler = positions_in_time(
        geometry, crank_angle, crank_velocity, crank_acceleration, step)
    state = solve_state(geometry, crank_angle, crank_velocity, crank_acceleration)
    sweep = solve_states(geometry, np.linspace(-math.pi, math.pi, 4097),
                         crank_velocity, crank_acceleration)
    pairs = {
        'slider_angular_velocity': (FD1 @ theta4 / step, 1),
        'slider_angular_acceleration': (FD2 @ theta4 / step ** 2, 2),
        'coupler_velocity': (FD1 @ coupler / step, 1),
        'coupler_acceleration': (FD2 @ coupler / step ** 2, 2),
    }
    errors = {}
    for field, (numeric, order) in pairs.items():
        analytic = getattr(state, field)
        amplitude = max(float(np.max(np.abs(sweep[field]))), abs(analytic))
        errors[field] = (abs(numeric - analytic) / amplitude, order)
    return errors


FD_TOLERANCE = {1: 1e-6, 2: 1e-6}


@settings(max_examples=400, deadline=None)
@given(geometries(crank_ratio=(0.05, 0.95), long_crank_ratio=(1.05, 5.0),
                  offset_fraction=(0.01, 0.95)),
       st.floats(-math.pi, math.pi), st.floats(0.1, 100.0), st.sampled_from([1.0, -1.0]),
       st.floats(-1e4, 1e4))
def test_rates_match_finite_differences(geometry, crank_angle, speed, direction,
                                        crank_acceleration):
    errors = fd_errors(geometry, crank_angle, direction * speed, crank_acceleration)
    for field, (error, order) in errors.items():
        assert error < FD_TOLERANCE[order], field


def test_rates_match_finite_differences_paper_revolution():
    geometry = paper_geometry()
    for crank_angle in np.linspace(-math.pi, math.pi, 73):
        errors = fd_errors(geometry, float(crank_angle), PAPER_OMEGA2, 0.0)
        for field, (error, order) in errors.items():
            assert error < FD_TOLERANCE[order], field


def test_fd_check_detects_a_wrong_rate():
    """The FD comparison is sharp enough to see a 1e-4 relative error."""
    geometry = paper_geometry()
    step = fd_step(geometry, PAPER_OMEGA2, 0.0)
    theta4, _ = positions_in_time(geometry, 0.3, PAPER_OMEGA2, 0.0, step)
    omega4 = solve_state(geometry, 0.3, PAPER_OMEGA2).slider_angular_velocity
    assert abs(FD1 @ theta4 / step - omega4) < 1e-9 * abs(omega4)
    assert abs(FD1 @ theta4 / step - omega4 * (1 + 1e-4)) > 1e-5 * abs(omega4)


# --------------------------------------------------------------------------
# Scalar solve_state vs vectorised solve_states
# --------------------------------------------------------------------------

def field_floors(geometry, states):
    """
    Absolute floor per field: the sum of |terms| of its formula (see kinematics.py).

    A value computed as a sum of terms carries a rounding error of a few eps
    of the sum of |terms|, however small the value itself (e.g. w4 near a
    slider extreme, where sin(theta2 - theta4) cancels to ~eps).  So both paths
    may differ by that much; 1e-12 of it is ~4500 ulps of headroom.
    """
    crank, offset = geometry.crank_length, geometry.slider_offset
    coupler = states['coupler_length']
    omega2 = np.abs(states['crank_velocity'])
    alpha2 = np.abs(states['crank_acceleration'])
    omega4 = np.abs(states['slider_angular_velocity'])
    alpha4 = np.abs(states['slider_angular_acceleration'])
    speed = np.abs(states['coupler_velocity'])
    r_squared = coupler ** 2 + offset ** 2
    return {
        'crank_angle': np.full_like(coupler, math.pi),
        'crank_velocity': omega2,
        'crank_acceleration': alpha2,
        'slider_angle': np.full_like(coupler, math.pi),
        'slider_angular_velocity': crank * omega2 / coupler,
        'slider_angular_acceleration': (crank * alpha2 + crank * omega2 ** 2
                                        + offset * omega4 ** 2 + 2 * speed * omega4) / coupler,
        'coupler_length': r_squared / coupler,
        'coupler_velocity': crank * omega2 + offset * omega4,
        'coupler_acceleration': (crank * alpha2 + crank * omega2 ** 2 + offset * alpha4
                                 + coupler * omega4 ** 2),
    }


def compare_scalar_vector(geometry, theta2, omega2, alpha2):
    vector = solve_states(geometry, theta2, omega2, alpha2)
    assert set(vector) == set(STATE_FIELDS)
    scalar = np.array([solve_state(geometry, *map(float, args))
                       for args in zip(theta2, omega2, alpha2)])
    floors = field_floors(geometry, vector)
    worst = 0.0
    for index, field in enumerate(STATE_FIELDS):
        assert vector[field].shape == theta2.shape
        assert vector[field].dtype == np.float64
        difference = np.abs(scalar[:, index] - vector[field])
        if field in ('crank_angle', 'slider_angle'):
            difference = np.abs(angle_difference(scalar[:, index], vector[field]))
        scale = np.maximum(np.abs(scalar[:, index]), floors[field])
        relative = float(np.max(difference / scale))
        assert relative <= 1e-12, field
        worst = max(worst, relative)
    return worst


@settings(max_examples=12, deadline=None)
@given(geometries(), seeds)
def test_scalar_matches_vector(geometry, seed):
    rng = np.random.default_rng(seed)
    count = 10_000
    compare_scalar_vector(geometry, rng.uniform(-1e3, 1e3, count),
                          rng.uniform(-1e3, 1e3, count), rng.uniform(-1e5, 1e5, count))


def test_vector_broadcasting_and_shapes():
    geometry = paper_geometry('negative')
    angles = np.linspace(-4.0, 4.0, 7)
    result = solve_states(geometry, angles, PAPER_OMEGA2)
    for field in STATE_FIELDS:
        assert result[field].shape == (7,)
    np.testing.assert_array_equal(result['crank_velocity'], np.full(7, PAPER_OMEGA2))
    np.testing.assert_array_equal(result['crank_acceleration'], np.zeros(7))
    for angle, omega4 in zip(angles, result['slider_angular_velocity']):
        assert omega4 == pytest.approx(
            solve_state(geometry, float(angle), PAPER_OMEGA2).slider_angular_velocity,
            rel=1e-12, abs=1e-15)
    grid = solve_states(geometry, angles[:, None], np.array([1.0, -2.0, 3.0])[None, :],
                        np.array([[0.5]]))
    for field in STATE_FIELDS:
        assert grid[field].shape == (7, 3)
    assert grid['crank_acceleration'].min() == grid['crank_acceleration'].max() == 0.5
    zero_d = solve_states(geometry, 0.25)
    for field in STATE_FIELDS:
        assert zero_d[field].shape == ()
        assert float(zero_d[field]) == pytest.approx(
            getattr(solve_state(geometry, 0.25), field), rel=1e-12, abs=1e-15)
    with pytest.raises(ValueError):
        solve_states(geometry, np.zeros(3), np.zeros(4))


# --------------------------------------------------------------------------
# crank_motion and wrap_angle
# --------------------------------------------------------------------------

@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e5, 1e5),
       st.floats(-10.0, 10.0), st.floats(-10.0, 10.0))
def test_crank_motion(theta0, omega, alpha, t1, t2):
    assert crank_motion(theta0, omega, alpha, 0.0) == (theta0, omega, alpha)
    theta, velocity, acceleration = crank_motion(theta0, omega, alpha, t1)
    assert acceleration == alpha
    assert velocity == pytest.approx(omega + alpha * t1, rel=1e-15, abs=1e-12)
    # Semigroup: running t2 from the state at t1 equals running t1 + t2.
    later = crank_motion(theta, velocity, acceleration, t2)
    direct = crank_motion(theta0, omega, alpha, t1 + t2)
    scale = abs(theta0) + abs(omega) * (abs(t1) + abs(t2)) + abs(alpha) * (
        abs(t1) + abs(t2)) ** 2
    assert abs(later[0] - direct[0]) <= 16 * EPS * scale
    assert abs(later[1] - direct[1]) <= 16 * EPS * (abs(omega) + abs(alpha) * (
        abs(t1) + abs(t2)))


def test_crank_motion_is_unwrapped_and_consistent_with_finite_differences():
    theta0, omega, alpha = 3.0, 15.0, -2.5
    h = 1e-3
    samples = np.array([crank_motion(theta0, omega, alpha, t)[0]
                        for t in 0.7 + h * FD_OFFSETS])
    theta, velocity, acceleration = crank_motion(theta0, omega, alpha, 0.7)
    assert theta > math.pi  # not wrapped
    assert FD1 @ samples / h == pytest.approx(velocity, rel=1e-10)
    assert FD2 @ samples / h ** 2 == pytest.approx(acceleration, rel=1e-6)


@pytest.mark.parametrize('angle, expected', [
    (math.pi, math.pi), (-math.pi, math.pi), (0.0, 0.0), (-0.0, 0.0),
    (3 * math.pi, math.pi), (-3 * math.pi, math.pi), (TWO_PI, 0.0),
    (1.0, 1.0), (-1.0, -1.0), (math.pi / 2 + TWO_PI, math.pi / 2),
])
def test_wrap_angle_cases(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=4 * math.ulp(abs(angle) + 4))
    wrapped = solve_states(paper_geometry(), np.array([angle]))['crank_angle'][0]
    assert wrapped == pytest.approx(expected, abs=4 * math.ulp(abs(angle) + 4))


@pytest.mark.parametrize('angle', [
    math.nextafter(math.pi, 4.0), math.nextafter(-math.pi, -4.0),
    math.nextafter(3 * math.pi, 10.0), math.nextafter(-3 * math.pi, -10.0),
    math.nextafter(101 * math.pi, 1e3), math.pi * (1 + 1e-16),
])
def test_wrap_angle_just_past_pi_stays_in_half_open_interval(angle):
    """(pi - a) % TWO_PI rounds up to TWO_PI itself for pi - a just below 0."""
    for wrapped in (wrap_angle(angle),
                    float(solve_states(paper_geometry(), angle)['crank_angle']),
                    solve_state(paper_geometry(), angle).crank_angle):
        assert -math.pi < wrapped <= math.pi
        assert abs(math.remainder(wrapped - angle, TWO_PI)) <= ulp_angle(angle)


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_wrap_angle_range_and_congruence(angle):
    wrapped = wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi
    if abs(angle) <= 1e6:
        # wrapped = angle - 2 pi k to the rounding of ulp_angle.
        assert abs(math.remainder(wrapped - angle, TWO_PI)) <= ulp_angle(angle)
        assert abs(wrapped - math.remainder(angle, TWO_PI)) <= ulp_angle(angle) or (
            abs(abs(wrapped - math.remainder(angle, TWO_PI)) - TWO_PI) <= ulp_angle(angle))


@given(st.floats(-1e6, 1e6), st.integers(-1000, 1000))
def test_wrap_angle_periodic(angle, turns):
    shifted = angle + turns * TWO_PI
    tolerance = ulp_angle(angle) + ulp_angle(shifted) + 2 * math.ulp(abs(shifted))
    assert abs(math.remainder(wrap_angle(shifted) - wrap_angle(angle), TWO_PI)) <= tolerance


# --------------------------------------------------------------------------
# Independent numerical solution of the loop equations (paper Eq. 4-5)
# --------------------------------------------------------------------------

def loop_equations(unknowns, geometry, crank_angle):
    """Paper Eq. 4 and 5 in (theta4, signed L3)."""
    theta4, coupler = unknowns
    ground, crank, offset = (geometry.ground_length, geometry.crank_length,
                             geometry.slider_offset)
    return [-ground + crank * math.cos(crank_angle) + coupler * math.sin(theta4)
            - offset * math.cos(theta4),
            crank * math.sin(crank_angle) - coupler * math.cos(theta4)
            - offset * math.sin(theta4)]


def loop_jacobian(unknowns, geometry, crank_angle):
    theta4, coupler = unknowns
    offset = geometry.slider_offset
    return [[coupler * math.cos(theta4) + offset * math.sin(theta4), math.sin(theta4)],
            [coupler * math.sin(theta4) - offset * math.cos(theta4), -math.cos(theta4)]]


def numerical_loop_roots(geometry, crank_angle, grid_points=720):
    """
    All (theta4, signed L3) solving Eq. 4-5, without the closed form.

    Eq. 8 (Eq. 4-5 with L3 eliminated) has one unknown; its sign changes on a
    grid of theta4 bracket the roots, brentq refines them, a rough L3 comes
    from Eq. 5 / Eq. 4 by least squares at that theta4, and Newton on the full
    2x2 system (Eq. 4-5) polishes both unknowns.
    """
    ground, crank, offset = (geometry.ground_length, geometry.crank_length,
                             geometry.slider_offset)
    c2, s2 = math.cos(crank_angle), math.sin(crank_angle)

    def eq8(theta4):
        return (crank * c2 - ground) * math.cos(theta4) + crank * s2 * math.sin(theta4) - offset

    grid = np.linspace(-math.pi, math.pi, grid_points + 1)
    values = [eq8(theta) for theta in grid]
    roots = []
    for left, right, f_left, f_right in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if f_left == 0.0 or f_left * f_right < 0.0:
            theta4 = optimize.brentq(eq8, left, right, xtol=1e-15, rtol=4 * EPS)
            # L3 minimising |Eq. 4|^2 + |Eq. 5|^2 at this theta4 (d . n).
            coupler = (math.sin(theta4) * (ground - crank * c2 + offset * math.cos(theta4))
                       + math.cos(theta4) * (crank * s2 - offset * math.sin(theta4)))
            unknowns = np.array([theta4, coupler])
            for _ in range(4):
                step = np.linalg.solve(loop_jacobian(unknowns, geometry, crank_angle),
                                       loop_equations(unknowns, geometry, crank_angle))
                unknowns = unknowns - step
            roots.append((float(unknowns[0]), float(unknowns[1])))
    return roots


@settings(max_examples=300, deadline=None)
@given(geometries(offset_fraction=(0.01, 0.95)), crank_angles)
def test_closed_form_matches_numerical_loop_solution(geometry, crank_angle):
    roots = numerical_loop_roots(geometry, crank_angle)
    assert len(roots) == 2
    sign = geometry.branch_sign
    on_branch = [root for root in roots if root[1] * sign > 0.0]
    assert len(on_branch) == 1
    theta4, signed_coupler = on_branch[0]
    scale = geometry.ground_length + geometry.crank_length
    assert max(abs(v) for v in loop_equations(on_branch[0], geometry, crank_angle)) \
        < 1e-13 * scale
    state = solve_state(geometry, crank_angle)
    assert abs(angle_difference(state.slider_angle, theta4)) < 1e-10
    assert abs(sign * state.coupler_length - signed_coupler) < 1e-12
    # The other root is the other branch.
    other = Geometry(geometry.ground_length, geometry.crank_length, geometry.slider_offset,
                     'negative' if sign > 0 else 'positive')
    theta4_other, coupler_other = [root for root in roots if root[1] * sign < 0.0][0]
    other_state = solve_state(other, crank_angle)
    assert abs(angle_difference(other_state.slider_angle, theta4_other)) < 1e-10
    assert abs(-sign * other_state.coupler_length - coupler_other) < 1e-12


def test_negative_branch_coupler_direction():
    """On the negative branch theta3 = theta4 - 90 deg: B->A = L3 (sin th4, -cos th4)."""
    geometry = paper_geometry('negative')
    state = solve_state(geometry, 45 * DEG)
    theta3 = state.slider_angle - math.pi / 2
    b_point = np.array([geometry.ground_length, 0.0]) + geometry.slider_offset * np.array(
        [math.cos(state.slider_angle), math.sin(state.slider_angle)])
    a_point = b_point + state.coupler_length * np.array([math.cos(theta3), math.sin(theta3)])
    np.testing.assert_allclose(
        a_point, geometry.crank_length * np.array([math.cos(45 * DEG), math.sin(45 * DEG)]),
        rtol=0, atol=1e-17)


# --------------------------------------------------------------------------
# The paper's errors, as executable documentation
# --------------------------------------------------------------------------

def paper_symbols(state, geometry):
    """Map our state to the paper's symbols: its L3, L3', L3'' are our signed ones."""
    sign = geometry.branch_sign
    return {
        'L1': geometry.ground_length, 'L2': geometry.crank_length,
        'L4': geometry.slider_offset, 'th2': state.crank_angle, 'th4': state.slider_angle,
        'w2': state.crank_velocity, 'a2': state.crank_acceleration,
        'w4': state.slider_angular_velocity, 'a4': state.slider_angular_acceleration,
        'L3': sign * state.coupler_length, 'dL3': sign * state.coupler_velocity,
        'ddL3': sign * state.coupler_acceleration,
    }


def paper_eq20(p, coriolis_factor=1.0):
    """Paper Eq. 20 as printed (coriolis_factor=1: a single L3' w4 cos th4 term)."""
    c4, s4 = math.cos(p['th4']), math.sin(p['th4'])
    numerator = (p['L2'] * p['w2'] ** 2 * math.cos(p['th2'])
                 + p['L2'] * p['a2'] * math.sin(p['th2'])
                 + p['L3'] * p['w4'] ** 2 * s4 - p['L4'] * p['w4'] ** 2 * c4
                 - coriolis_factor * p['dL3'] * p['w4'] * c4
                 - (p['L3'] * c4 + p['L4'] * s4) * p['a4'])
    return numerator / s4


def fd_coupler_acceleration(geometry, crank_angle, omega2, alpha2):
    step = fd_step(geometry, omega2, alpha2)
    _, coupler = positions_in_time(geometry, crank_angle, omega2, alpha2, step)
    return float(FD2 @ coupler / step ** 2)


def test_paper_error_eq20_single_coriolis_term():
    """(a) Eq. 20 drops a factor 2 on L3' w4 cos th4 (Eq. 19 has -2 w4 L3' cos th4)."""
    geometry = paper_geometry()
    state = solve_state(geometry, 45 * DEG, PAPER_OMEGA2, 0.0)
    p = paper_symbols(state, geometry)
    reference = fd_coupler_acceleration(geometry, 45 * DEG, PAPER_OMEGA2, 0.0)
    ours = p['ddL3']
    printed = paper_eq20(p)
    assert abs(ours - reference) < 1e-7 * abs(reference)
    discrepancy = printed - reference
    assert abs(discrepancy) > 0.01 * abs(reference)
    # The whole discrepancy is the missing L3' w4 cos th4 / sin th4 term ...
    assert discrepancy == pytest.approx(
        p['dL3'] * p['w4'] * math.cos(p['th4']) / math.sin(p['th4']), rel=1e-6)
    # ... and with the factor 2 of Eq. 19 restored, Eq. 20 is ours.
    assert paper_eq20(p, coriolis_factor=2.0) == pytest.approx(ours, rel=1e-12)


@settings(max_examples=100, deadline=None)
@given(geometries(crank_ratio=(0.05, 0.95), long_crank_ratio=(1.05, 5.0),
                  offset_fraction=(0.01, 0.95)),
       st.floats(-math.pi, math.pi), st.floats(1.0, 100.0), st.floats(-1e3, 1e3))
def test_corrected_eq20_is_ours(geometry, crank_angle, omega2, alpha2):
    state = solve_state(geometry, crank_angle, omega2, alpha2)
    p = paper_symbols(state, geometry)
    sin4 = abs(math.sin(p['th4']))
    if sin4 < 0.1:
        return  # Eq. 20 divides by sin th4; ours does not (see the module docstring).
    scale = (p['L2'] * (abs(p['a2']) + p['w2'] ** 2) + geometry.slider_offset * abs(p['a4'])
             + state.coupler_length * (p['w4'] ** 2 + abs(p['a4']))
             + abs(p['dL3'] * p['w4'])) / sin4
    assert abs(paper_eq20(p, coriolis_factor=2.0) - p['ddL3']) < 1e-12 * scale


def test_paper_error_eq14_l3_instead_of_l4():
    """(b) Eq. 14 prints w4 (L3 cos th4 + L3 sin th4); d/dt Eq. 4 has L4 sin th4."""
    geometry = paper_geometry()
    crank_angle = 45 * DEG
    state = solve_state(geometry, crank_angle, PAPER_OMEGA2, 0.0)
    p = paper_symbols(state, geometry)
    c4, s4 = math.cos(p['th4']), math.sin(p['th4'])
    lhs = p['L2'] * p['w2'] * math.sin(p['th2'])
    printed = p['dL3'] * s4 + p['w4'] * (p['L3'] * c4 + p['L3'] * s4)
    corrected = p['dL3'] * s4 + p['w4'] * (p['L3'] * c4 + p['L4'] * s4)
    assert abs(corrected - lhs) < 1e-12 * abs(lhs)
    assert abs(printed - lhs) > 0.1 * abs(lhs)
    # Independently of our rates: Eq. 4 says L2 cos th2 = L1 - L3 sin th4 + L4 cos th4,
    # so d/dt (L3 sin th4 - L4 cos th4) = L2 w2 sin th2; differentiate it numerically.
    step = fd_step(geometry, PAPER_OMEGA2, 0.0)
    theta4, coupler = positions_in_time(geometry, crank_angle, PAPER_OMEGA2, 0.0, step)
    derivative = FD1 @ (coupler * np.sin(theta4) - geometry.slider_offset * np.cos(theta4)) \
        / step
    assert derivative == pytest.approx(lhs, rel=1e-9)
    assert derivative == pytest.approx(corrected, rel=1e-9)
    assert abs(derivative - printed) > 0.1 * abs(lhs)


def test_paper_error_eq26_is_not_the_coupler_minimum():
    """(c) Eq. 26 gives 19.58 / 39.58 mm; the true extremes are at theta2 = 0 and pi."""
    geometry = paper_geometry()
    ground, crank, offset = 30 * MM, 10 * MM, 5 * MM
    paper_min = math.sqrt(ground ** 2 - offset ** 2) - crank
    paper_max = math.sqrt(ground ** 2 - offset ** 2) + crank
    assert abs(paper_min - 19.58 * MM) < 0.005 * MM  # the paper's printed values
    assert abs(paper_max - 39.58 * MM) < 0.005 * MM
    at_zero = solve_state(geometry, 0.0).coupler_length
    at_pi = solve_state(geometry, math.pi).coupler_length
    assert at_zero == pytest.approx(math.sqrt((ground - crank) ** 2 - offset ** 2), rel=1e-15)
    assert at_pi == pytest.approx(math.sqrt((ground + crank) ** 2 - offset ** 2), rel=1e-15)
    assert at_zero < 19.58 * MM - 0.2 * MM
    assert at_pi > 39.58 * MM + 0.1 * MM
    sweep = solve_states(geometry, np.linspace(-math.pi, math.pi, 100001))['coupler_length']
    assert sweep.min() == pytest.approx(at_zero, rel=1e-12)
    assert sweep.max() == pytest.approx(at_pi, rel=1e-12)


def paper_eq12_roots(geometry, crank_angle):
    """Paper Eq. 11-12: theta4 = 2 atan((-B +/- sqrt(B^2 - 4 A C)) / (2 A))."""
    ground, crank, offset = (geometry.ground_length, geometry.crank_length,
                             geometry.slider_offset)
    a_coef = ground - crank * math.cos(crank_angle) - offset
    b_coef = 2 * crank * math.sin(crank_angle)
    c_coef = crank * math.cos(crank_angle) - ground - offset
    root = math.sqrt(b_coef ** 2 - 4 * a_coef * c_coef)
    return (2 * math.atan((-b_coef + root) / (2 * a_coef)),
            2 * math.atan((-b_coef - root) / (2 * a_coef)))


def eq8(geometry, crank_angle, theta4):
    return ((geometry.crank_length * math.cos(crank_angle) - geometry.ground_length)
            * math.cos(theta4)
            + geometry.crank_length * math.sin(crank_angle) * math.sin(theta4)
            - geometry.slider_offset)


def test_paper_error_eq12_roots_are_not_plus_minus_each_other():
    """(d) Eq. 12 claims roots r1 = +theta4, r2 = -theta4; they are 84.88 and -119.17 deg."""
    geometry = paper_geometry()
    plus, minus = paper_eq12_roots(geometry, 45 * DEG)
    assert abs(math.degrees(plus) - 84.88) < 0.01
    assert abs(math.degrees(minus) - (-119.17)) < 0.01
    assert abs(math.degrees(plus + minus)) > 30.0
    for root in (plus, minus):
        assert abs(eq8(geometry, 45 * DEG, root)) < 1e-15
    assert abs(eq8(geometry, 45 * DEG, -plus)) > 1e-3  # -84.88 deg is not a solution
    assert solve_state(geometry, 45 * DEG).slider_angle == pytest.approx(plus, abs=1e-13)
    assert solve_state(paper_geometry('negative'), 45 * DEG).slider_angle == pytest.approx(
        minus, abs=1e-13)


def test_paper_error_eq6_is_0_over_0_inside_the_operating_range():
    """(e) Eq. 6, L3 = (L2 sin th2 - L4 sin th4) / cos th4, is 0/0 where theta4 = 90 deg."""
    geometry = paper_geometry()

    def theta4_minus_right_angle(crank_angle):
        return solve_state(geometry, crank_angle).slider_angle - math.pi / 2

    # theta4 spans 80.4..120 deg (its extremes are at theta2 = 80.4 and -60 deg).
    crank_angle = optimize.brentq(theta4_minus_right_angle, -60 * DEG, 80 * DEG, xtol=1e-16)
    state = solve_state(geometry, crank_angle, PAPER_OMEGA2)
    numerator = (geometry.crank_length * math.sin(crank_angle)
                 - geometry.slider_offset * math.sin(state.slider_angle))
    denominator = math.cos(state.slider_angle)
    assert abs(denominator) < 1e-14
    assert abs(numerator) < 1e-14 * geometry.ground_length
    # Our L3 is finite and smooth there: equals the tangent length and its FD slope.
    assert math.isfinite(state.coupler_length) and state.coupler_length > 20 * MM
    step = 1e-4
    around = solve_states(geometry, crank_angle + step * FD_OFFSETS)['coupler_length']
    assert FD1 @ around / step == pytest.approx(state.coupler_velocity / PAPER_OMEGA2,
                                                rel=1e-9)
    assert abs(FD2 @ around / step ** 2) < 1.0  # bounded curvature [m/rad^2]
    # Eq. 6 loses all significance near that state: its condition number,
    # (|L2 sin th2| + |L4 sin th4|) / |L3 cos th4|, exceeds 1 / eps.
    assert (abs(geometry.crank_length * math.sin(crank_angle))
            + geometry.slider_offset) / (state.coupler_length * abs(denominator)) > 1 / EPS

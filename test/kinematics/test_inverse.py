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
Tests of the coupler-length inverse (iscm_ros.kinematics.inverse).

Checked against the forward closed form (round trip), against an independent numerical
root (scipy's brentq on the forward closed form), the rate against the closed form's
dL3/dt and against finite differences of the inverse itself, and the root choice
(side, continuity, extremes) through sweeps of lengths.
"""

import math
import re
import sys

from hypothesis import given, settings, strategies as st
from iscm_ros.kinematics import (ASSEMBLY_BRANCHES, CouplerLengthError,
                                 crank_angle_from_coupler_length,
                                 crank_angles_from_coupler_lengths, CRANK_SIDES,
                                 crank_velocities_from_coupler_velocities,
                                 crank_velocity_from_coupler_velocity, Geometry, solve_state,
                                 solve_states, TWO_PI, UNOBSERVABLE_SINE)
import numpy as np
import pytest
from scipy.optimize import brentq

EPS = sys.float_info.epsilon
PAPER = Geometry(0.030, 0.010, 0.005)


@st.composite
def geometries(draw):
    """Geometries of both branches, L2 < L1 and L2 > L1, ground in [1e-3, 10] m."""
    ground = draw(st.floats(1e-3, 10.0))
    ratio = draw(st.one_of(st.floats(0.01, 0.99), st.floats(1.01, 10.0)))
    crank = ground * ratio
    offset = draw(st.floats(0.0, 0.99)) * abs(ground - crank)
    return Geometry(ground, crank, offset, draw(st.sampled_from(ASSEMBLY_BRANCHES)))


def length_at(geometry, fraction):
    """Return the coupler length ``fraction`` of the way from its minimum to its maximum."""
    low, high = geometry.min_coupler_length, geometry.max_coupler_length
    return np.clip(low + np.asarray(fraction) * (high - low), low, high)


def forward_length(geometry, angle):
    return solve_state(geometry, angle).coupler_length


@settings(deadline=None)  # correctness, not timing: the machine is shared
@given(geometries(), st.floats(0.0, 1.0), st.sampled_from(CRANK_SIDES))
def test_forward_of_the_inverse_is_the_length(geometry, fraction, side):
    coupler = float(length_at(geometry, fraction))
    angle = crank_angle_from_coupler_length(geometry, coupler, side)
    assert (0.0 <= angle <= math.pi) if side == 'upper' else (-math.pi <= angle <= 0.0)
    assert forward_length(geometry, angle) == pytest.approx(coupler, rel=1e-12, abs=0.0)


@settings(deadline=None)
@given(geometries(), st.floats(0.0, 1.0))
def test_the_roots_are_mirror_images(geometry, fraction):
    coupler = float(length_at(geometry, fraction))
    assert crank_angle_from_coupler_length(geometry, coupler, 'lower') \
        == -crank_angle_from_coupler_length(geometry, coupler, 'upper')


@settings(deadline=None)
@given(geometries(), st.floats(1e-3, 1.0 - 1e-3), st.sampled_from(CRANK_SIDES))
def test_the_inverse_matches_a_numerical_root_of_the_forward_form(geometry, fraction, side):
    coupler = float(length_at(geometry, fraction))
    sign = 1.0 if side == 'upper' else -1.0
    # L3(theta2) rises monotonically over [0, pi]: one bracketed root.
    root = brentq(lambda angle: forward_length(geometry, sign * angle) - coupler,
                  0.0, math.pi, xtol=1e-15, rtol=4 * EPS)
    angle = crank_angle_from_coupler_length(geometry, coupler, side)
    # d theta2 / d L3 = L3 / (L1 L2 sin theta2): the length's rounding, seen in the angle.
    slope = coupler / (geometry.ground_length * geometry.crank_length * math.sin(root))
    tolerance = 1e-12 + 16 * EPS * (geometry.ground_length + geometry.crank_length) ** 2 \
        / coupler * slope
    assert angle == pytest.approx(sign * root, abs=tolerance)


def test_the_extremes_are_where_the_roots_meet():
    for side in CRANK_SIDES:
        assert crank_angle_from_coupler_length(PAPER, PAPER.min_coupler_length, side) == 0.0
        assert abs(crank_angle_from_coupler_length(PAPER, PAPER.max_coupler_length, side)) \
            == math.pi


@pytest.mark.parametrize('coupler', [
    PAPER.min_coupler_length * (1.0 - 4 * EPS), PAPER.max_coupler_length * (1.0 + 4 * EPS),
    0.0, -0.02, math.nan, math.inf, -math.inf])
def test_a_length_outside_the_range_is_refused_naming_it(coupler):
    with pytest.raises(CouplerLengthError, match=r'^coupler_length = .* m: outside \['):
        crank_angle_from_coupler_length(PAPER, coupler)
    with pytest.raises(CouplerLengthError, match=re.escape(f'coupler_length = {coupler!r} m')):
        crank_angles_from_coupler_lengths(PAPER, [0.03, coupler, 0.03])


def test_an_unknown_crank_side_is_refused():
    with pytest.raises(CouplerLengthError, match=r"^crank_side = 'left': must be one of"):
        crank_angle_from_coupler_length(PAPER, 0.03, 'left')
    with pytest.raises(CouplerLengthError, match=r"^crank_side = 'left'"):
        crank_angles_from_coupler_lengths(PAPER, [0.03], 'left')


@settings(deadline=None)
@given(geometries(), st.sampled_from(CRANK_SIDES))
def test_the_numpy_path_agrees_with_the_scalar_path(geometry, side):
    lengths = length_at(geometry, np.linspace(0.0, 1.0, 101))
    angles = crank_angles_from_coupler_lengths(geometry, lengths.reshape(101, 1), side)
    assert angles.shape == (101, 1)
    scalar = [crank_angle_from_coupler_length(geometry, float(length), side)
              for length in lengths]
    np.testing.assert_allclose(angles.ravel(), scalar, rtol=4 * EPS, atol=4 * EPS)


@pytest.mark.parametrize('side', CRANK_SIDES)
def test_continuity_through_a_sweep_crossing_both_extremes(side):
    # Min -> max -> min -> max twice over: the angle reflects at 0 and +-pi, never jumps.
    low, high = PAPER.min_coupler_length, PAPER.max_coupler_length
    wave = np.abs(np.mod(np.linspace(0.0, 4.0, 4001), 2.0) - 1.0)  # 1 -> 0 -> 1 ...
    lengths = np.clip(low + (1.0 - wave) * (high - low), low, high)
    assert lengths[0] == low and lengths.max() == high
    previous = None
    angles = []
    for length in lengths:
        previous = crank_angle_from_coupler_length(PAPER, float(length), side, previous)
        angles.append(previous)
    angles = np.array(angles)
    sign = 1.0 if side == 'upper' else -1.0
    assert np.all(sign * angles >= 0.0) and np.all(sign * angles <= math.pi)
    # The largest length step of the sweep moves theta2 by < 0.2 rad even at an extreme.
    assert np.max(np.abs(np.diff(angles))) < 0.2
    assert abs(angles[1000]) == math.pi and angles[2000] == 0.0


def test_continuity_picks_the_turn_nearest_the_last_angle():
    coupler = forward_length(PAPER, 1.0)
    for turns in (-3, 0, 2):
        previous = 1.1 + TWO_PI * turns
        angle = crank_angle_from_coupler_length(PAPER, coupler, 'upper', previous)
        assert angle == pytest.approx(1.0 + TWO_PI * turns, abs=1e-12)
    # At L3max on the lower side, -pi and +pi are the same angle: the nearer one is kept.
    assert crank_angle_from_coupler_length(PAPER, PAPER.max_coupler_length, 'lower',
                                           3.0) == math.pi


@settings(deadline=None)
@given(geometries(), st.floats(0.05, math.pi - 0.05), st.floats(-100.0, 100.0),
       st.sampled_from(CRANK_SIDES))
def test_the_crank_velocity_reproduces_the_closed_form_rate(geometry, magnitude, omega, side):
    angle = magnitude if side == 'upper' else -magnitude
    coupler_velocity = solve_state(geometry, angle, omega).coupler_velocity
    velocity, observable = crank_velocity_from_coupler_velocity(geometry, angle,
                                                                coupler_velocity)
    assert observable
    assert velocity == pytest.approx(omega, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize('side', CRANK_SIDES)
def test_the_crank_velocity_matches_finite_differences_of_the_inverse(side):
    coupler_velocity = 0.37  # m/s
    step = 1e-7  # m
    lengths = length_at(PAPER, np.linspace(0.02, 0.98, 49))
    for length in map(float, lengths):
        angle = crank_angle_from_coupler_length(PAPER, length, side)
        derivative = (crank_angle_from_coupler_length(PAPER, length + step, side)
                      - crank_angle_from_coupler_length(PAPER, length - step, side)) / (2 * step)
        velocity, observable = crank_velocity_from_coupler_velocity(PAPER, angle,
                                                                    coupler_velocity)
        assert observable
        assert velocity == pytest.approx(derivative * coupler_velocity, rel=1e-6)


def test_the_crank_velocity_at_the_extremes_is_zero_and_unobservable():
    angles = [0.0, math.pi, -math.pi, 0.5 * UNOBSERVABLE_SINE, 0.1]
    velocities, observable = crank_velocities_from_coupler_velocities(PAPER, angles, 0.2)
    assert observable.tolist() == [False, False, False, False, True]
    assert np.all(np.isfinite(velocities)) and velocities[:4].tolist() == [0.0] * 4
    for angle, velocity, seen in zip(angles, velocities, observable):
        assert crank_velocity_from_coupler_velocity(PAPER, angle, 0.2) \
            == pytest.approx((velocity, seen), rel=4 * EPS)


@settings(deadline=None)
@given(geometries())
def test_the_numpy_rate_agrees_with_the_scalar_rate_and_the_closed_form(geometry):
    angles = np.linspace(-3.0, 3.0, 61)
    rates = solve_states(geometry, angles, 2.5)['coupler_velocity']
    velocities, observable = crank_velocities_from_coupler_velocities(geometry, angles, rates)
    scalar = [crank_velocity_from_coupler_velocity(geometry, float(a), float(r))[0]
              for a, r in zip(angles, rates)]
    np.testing.assert_allclose(velocities, scalar, rtol=16 * EPS, atol=1e-12)
    away = np.abs(np.sin(angles)) > 0.05
    assert np.all(observable[away])
    np.testing.assert_allclose(velocities[away], 2.5, rtol=1e-9)

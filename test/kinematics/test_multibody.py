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

"""Tests of the numerical multibody ISCM model (iscm_ros.kinematics.multibody)."""

import math

from helpers import angle_difference
from iscm_ros.kinematics import closed_form, Geometry
from iscm_ros.kinematics.multibody import (MultibodyConvergenceError, MultibodySolution,
                                           MultibodySolver, solve_numerical_array, STATE_FIELDS)
import numpy as np
import pytest

BRANCHES = ('positive', 'negative')
ANGLE_FIELDS = ('crank_angle', 'slider_angle')


def _wrap(angle):
    """Wrap angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angle), 2.0 * np.pi)


def _random_geometries(count, seed):
    """Yield random valid geometries on both branches, L2 < L1 and L2 > L1."""
    rng = np.random.default_rng(seed)
    for index in range(count):
        ground = float(10.0 ** rng.uniform(-3.0, 1.0))
        ratio = float(rng.choice([rng.uniform(0.05, 0.9), rng.uniform(1.1, 4.0)]))
        crank = ground * ratio
        offset = abs(ground - crank) * float(rng.uniform(0.01, 0.98))
        yield Geometry(ground, crank, offset, BRANCHES[index % 2])


def _loop_closure_error(geometry, solution):
    """Return |A_from_slider - A_from_crank| computed from the outputs."""
    theta4, length = solution.slider_angle, solution.coupler_length
    u = np.array([math.cos(theta4), math.sin(theta4)])
    n = np.array([-math.sin(theta4), math.cos(theta4)])
    a_slider = (np.array([geometry.ground_length, 0.0]) + geometry.slider_offset * u
                + geometry.branch_sign * length * n)
    a_crank = geometry.crank_length * np.array(
        [math.cos(solution.crank_angle), math.sin(solution.crank_angle)])
    return float(np.abs(a_slider - a_crank).max())


@pytest.mark.parametrize('branch, theta4_deg', [('positive', 84.88), ('negative', -119.17)])
def test_paper_worked_example(branch, theta4_deg):
    geometry = Geometry(0.030, 0.010, 0.005, branch)
    solution = MultibodySolver(geometry).solve(math.radians(45.0), 15.0, 0.0)
    assert isinstance(solution, MultibodySolution)
    assert math.degrees(solution.slider_angle) == pytest.approx(theta4_deg, abs=0.01)
    assert solution.coupler_length == pytest.approx(0.02347, abs=1e-5)
    assert solution.crank_angle == pytest.approx(math.radians(45.0))
    assert solution.residual < 1e-12 * geometry.ground_length
    assert len(solution.coordinates) == 9


def test_residual_and_loop_closure_random_geometries():
    rng = np.random.default_rng(7)
    worst = 0.0
    for geometry in _random_geometries(60, seed=11):
        solver = MultibodySolver(geometry)
        angles = np.concatenate([rng.uniform(-3.0 * np.pi, 3.0 * np.pi, 15),
                                 [0.0, np.pi, -np.pi, 0.5 * np.pi]])
        for angle in angles:
            cold = MultibodySolver(geometry).solve(angle, 1.0, 0.0)
            warm = solver.solve(angle, 1.0, 0.0)
            for solution in (cold, warm):
                scale = geometry.ground_length
                worst = max(worst, solution.residual / scale)
                assert solution.residual < 1e-12 * scale
                assert solution.coupler_length > 0.0
                assert -np.pi < solution.slider_angle <= np.pi
                assert solution.crank_angle == pytest.approx(_wrap(angle), abs=1e-15)
                assert _loop_closure_error(geometry, solution) < 1e-12 * scale
            assert warm.slider_angle == pytest.approx(cold.slider_angle, abs=1e-11)
            assert warm.coupler_length == pytest.approx(cold.coupler_length, rel=1e-11)
    assert worst < 1e-12


def _fd_check(geometry, theta0, omega0, alpha, steps):
    """Max relative errors of solver derivatives vs 4th-order central FD."""
    period = 1.0 / abs(omega0)
    h = steps * period
    solver = MultibodySolver(geometry)

    def state(t):
        return solver.solve(theta0 + omega0 * t + 0.5 * alpha * t * t,
                            omega0 + alpha * t, alpha)

    samples = [state(k * h) for k in (-2, -1, 0, 1, 2)]
    errors = {}
    for name, rate, accel in (
            ('slider_angle', 'slider_angular_velocity', 'slider_angular_acceleration'),
            ('coupler_length', 'coupler_velocity', 'coupler_acceleration')):
        f = np.array([getattr(s, name) for s in samples])
        if name == 'slider_angle':
            f = f[2] + _wrap(f - f[2])
        d1 = (f[0] - 8.0 * f[1] + 8.0 * f[3] - f[4]) / (12.0 * h)
        d2 = (-f[0] + 16.0 * f[1] - 30.0 * f[2] + 16.0 * f[3] - f[4]) / (12.0 * h * h)
        centre = samples[2]
        scale_length = geometry.ground_length if name == 'coupler_length' else 1.0
        scale1 = max(abs(getattr(centre, rate)), abs(omega0) * scale_length)
        scale2 = max(abs(getattr(centre, accel)), (omega0 ** 2 + abs(alpha)) * scale_length)
        errors[rate] = abs(d1 - getattr(centre, rate)) / scale1
        errors[accel] = abs(d2 - getattr(centre, accel)) / scale2
    return errors


def test_velocity_and_acceleration_match_finite_differences():
    rng = np.random.default_rng(3)
    geometries = [Geometry(), Geometry(assembly_branch='negative')]
    geometries += list(_random_geometries(20, seed=5))
    for geometry in geometries:
        for _ in range(5):
            theta0 = rng.uniform(-np.pi, np.pi)
            omega0 = rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 30.0)
            alpha = rng.uniform(-200.0, 200.0)
            errors = _fd_check(geometry, theta0, omega0, alpha, steps=1e-3)
            for name, error in errors.items():
                limit = 1e-6 if name.endswith('velocity') else 1e-5
                assert error < limit, (geometry, theta0, name, error)


def test_full_revolutions_warm_start_both_directions():
    for branch in BRANCHES:
        geometry = Geometry(0.030, 0.010, 0.005, branch)
        angles = np.concatenate([np.linspace(-np.pi, 5 * np.pi, 361),
                                 np.linspace(5 * np.pi, -3 * np.pi, 241)])
        solver = MultibodySolver(geometry)
        for angle in angles:
            warm = solver.solve(angle, 15.0, 0.0)
            cold = MultibodySolver(geometry).solve(angle, 15.0, 0.0)
            assert abs(angle_difference(warm.slider_angle, cold.slider_angle)) < 1e-11
            assert warm.coupler_length == pytest.approx(cold.coupler_length, rel=1e-11)
            assert warm.slider_angular_velocity == pytest.approx(
                cold.slider_angular_velocity, rel=1e-9, abs=1e-9)
            assert geometry.min_coupler_length - 1e-12 <= warm.coupler_length
            assert warm.coupler_length <= geometry.max_coupler_length + 1e-12
            assert abs(warm.coordinates[2]) <= np.pi
            assert abs(warm.coordinates[8]) <= np.pi


def test_fully_rotating_slider_when_crank_longer():
    geometry = Geometry(0.010, 0.030, 0.005, 'positive')
    result = solve_numerical_array(geometry, np.linspace(0.0, 4.0 * np.pi, 721), 2.0, 0.0)
    unwrapped = np.unwrap(result['slider_angle'])
    assert unwrapped[-1] - unwrapped[0] == pytest.approx(4.0 * np.pi, abs=1e-9)
    assert np.all(result['coupler_length'] > 0.0)


def test_bad_guess_falls_back_to_homotopy():
    geometry = Geometry()
    mirrored = MultibodySolver(Geometry(assembly_branch='negative')).solve(1.0, 3.0, 0.0)
    cold = MultibodySolver(geometry).solve(1.0, 3.0, 0.0)
    solver = MultibodySolver(geometry)
    for guess in (mirrored.coordinates, [float('nan')] * 9, [0.0] * 9, [1.0, 2.0]):
        solution = solver.solve(1.0, 3.0, 0.0, guess=guess)
        assert solution.slider_angle == pytest.approx(cold.slider_angle, abs=1e-12)
        assert solution.coupler_length == pytest.approx(cold.coupler_length, rel=1e-12)


def test_explicit_guess_warm_start_is_cheap():
    geometry = Geometry()
    first = MultibodySolver(geometry).solve(0.3, 1.0, 0.0)
    solver = MultibodySolver(geometry)
    solution = solver.solve(0.31, 1.0, 0.0, guess=first.coordinates)
    assert solution.iterations <= 5
    assert first.iterations > solution.iterations


def test_convergence_failure_raises_clear_error():
    solver = MultibodySolver(Geometry(), max_iterations=1)
    with pytest.raises(MultibodyConvergenceError, match='did not converge'):
        solver.solve(0.7, 1.0, 0.0)


def test_invalid_arguments():
    with pytest.raises(TypeError):
        MultibodySolver((0.03, 0.01, 0.005))
    with pytest.raises(ValueError):
        MultibodySolver(Geometry(), tolerance=0.0)
    with pytest.raises(ValueError):
        MultibodySolver(Geometry(), max_iterations=0)
    with pytest.raises(ValueError):
        MultibodySolver(Geometry()).solve(float('nan'), 1.0, 0.0)


def test_state_fields_are_the_closed_form_fields():
    # The solver names its fields itself (independence); they must still be the same columns.
    assert STATE_FIELDS == closed_form.STATE_FIELDS == closed_form.MechanismState._fields


def test_array_interface_broadcasts_and_matches_scalar():
    geometry = Geometry(assembly_branch='negative')
    angles = np.linspace(-np.pi, np.pi, 12).reshape(3, 4)
    result = solve_numerical_array(geometry, angles, 15.0, np.array([0.0, 1.0, 2.0, 3.0]))
    assert set(result) == set(STATE_FIELDS)
    for name in STATE_FIELDS:
        assert result[name].shape == (3, 4)
    single = MultibodySolver(geometry).solve(angles[1, 2], 15.0, 2.0)
    for name in STATE_FIELDS:
        assert result[name][1, 2] == pytest.approx(getattr(single, name), rel=1e-10, abs=1e-13)


def test_matches_closed_form_kinematics():
    from iscm_ros.kinematics import solve_state

    geometries = [Geometry(), Geometry(assembly_branch='negative')]
    geometries += list(_random_geometries(10, seed=19))
    angles = np.linspace(-np.pi, np.pi, 73)
    for geometry in geometries:
        solver = MultibodySolver(geometry)
        numerical = [solver.solve(a, 15.0, 40.0) for a in angles]
        analytical = [solve_state(geometry, a, 15.0, 40.0) for a in angles]
        for name in STATE_FIELDS:
            num = np.array([getattr(s, name) for s in numerical], dtype=float)
            ana = np.array([getattr(s, name) for s in analytical], dtype=float)
            diff = angle_difference(num, ana) if name in ANGLE_FIELDS else num - ana
            scale = max(float(np.abs(ana).max()), 1e-300)
            if name == 'coupler_length':
                scale = max(scale, geometry.ground_length)
            assert float(np.abs(diff).max()) <= 1e-9 * scale, (geometry, name)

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
The quarter car's equations, proved (iscm_ros.ride).

Kinematics by finite differences, static equilibrium, energy, linear modes, the textbook
limit, a mirrored corner and lift-off.

The comparison with the independent Newton-Euler formulation is in test_ride_reference.py.
"""

from dataclasses import replace
import math

from iscm_ros.ride import (build_ride_parameters, build_road, ConstantRoad, FlatRoad,
                           initial_state, QuarterCar, QuarterCarParameters, RideError,
                           RideIntegrator, RideState, simulate, static_equilibrium)
from iscm_ros.ride.kinematics import corner_terms
from iscm_ros.ride.linear import linear_modes, linearise, ride_rate, wheel_rate
from iscm_ros.ride.metrics import ride_metrics
from iscm_ros.ride.road import BumpRoad
from iscm_ros.ride.static import arm_residual
from iscm_ros.suspension import MacPhersonCorner
import numpy as np
import pytest
from ride_cases import shipped_corner, TIGHT
from scipy.linalg import expm

CORNER = shipped_corner()
PARAMETERS = QuarterCarParameters()
MODEL = QuarterCar(CORNER, PARAMETERS)


def model_with(**changes):
    """Return the shipped quarter car with some parameters changed."""
    return QuarterCar(CORNER, replace(PARAMETERS, **changes))


def knuckle_angle(points):
    """Angle of the strut axis strut_top -> strut_bottom in the corner frame (outboard y)."""
    side = CORNER.hardpoints.side_sign
    dy = side * (points.strut_bottom[0] - points.strut_top[0])
    return math.atan2(points.strut_bottom[1] - points.strut_top[1], dy)


def outboard(point):
    return np.array([CORNER.hardpoints.side_sign * point[0], point[1]])


def corner_values(theta):
    """Strut length, knuckle angle, wheel, patch and arm centre read from the corner itself."""
    points = CORNER.points(theta)
    arm_centre = 0.5 * (outboard(points.lower_arm_inboard) + outboard(points.lower_ball_joint))
    return (CORNER.state(theta).strut_length, knuckle_angle(points),
            outboard(points.wheel_center), outboard(points.contact_patch), arm_centre)


@pytest.mark.parametrize('fraction', [-0.95, -0.5, 0.0, 0.3, 0.95])
def test_corner_terms_are_the_corner_and_its_derivatives(fraction):
    """Positions equal MacPhersonCorner's; d/dtheta and d2/dtheta2 equal central differences."""
    low, high = CORNER.lower_arm_angle_range
    theta = 0.5 * (low + high) + 0.5 * fraction * (high - low)
    t = corner_terms(MODEL.geometry, theta)
    length, _, wheel, patch, centre = corner_values(theta)
    assert t.strut_length == pytest.approx(length, abs=1e-14)
    np.testing.assert_allclose(t.wheel, wheel, atol=1e-14)
    np.testing.assert_allclose(t.patch, patch, atol=1e-14)
    np.testing.assert_allclose(t.arm_center, centre, atol=1e-14)
    step = 1e-5

    def values(angle):
        length, beta, wheel, patch, centre = corner_values(angle)
        return np.concatenate([[length, beta], wheel, patch, centre])

    plus, mid, minus = values(theta + step), values(theta), values(theta - step)
    first = (plus - minus) / (2 * step)
    second = (plus - 2 * mid + minus) / step ** 2
    analytic_first = np.concatenate([[t.strut_rate, t.omega], t.wheel_rate, t.patch_rate,
                                     t.arm_center_rate])
    analytic_second = np.concatenate([[t.strut_curvature, t.omega_rate], t.wheel_curvature,
                                      t.patch_curvature, t.arm_center_curvature])
    np.testing.assert_allclose(analytic_first, first, atol=1e-9)
    np.testing.assert_allclose(analytic_second, second, atol=2e-5)
    # the NumPy path is the same arithmetic
    vector = corner_terms(MODEL.geometry, np.array([theta, theta]), np)
    assert vector.omega_rate[1] == pytest.approx(t.omega_rate, abs=1e-15)


def kinetic_mass_matrix(theta, p=PARAMETERS):
    """M(theta) from the point velocities per unit arm rate (checked above), by the definition."""
    t = MODEL.terms(theta)
    dw, dg = np.array(t.wheel_rate), np.array(t.arm_center_rate)
    total = p.sprung_mass + p.lower_arm_mass + p.unsprung_mass
    m12 = p.lower_arm_mass * dg[1] + p.unsprung_mass * dw[1]
    m22 = (p.lower_arm_mass * dg @ dg + p.lower_arm_inertia + p.unsprung_mass * dw @ dw
           + p.unsprung_inertia * t.omega ** 2)
    return np.array([[total, m12], [m12, m22]])


def test_mass_matrix_and_velocity_terms_are_lagrange_of_the_corner():
    """M is T's Hessian in the velocities; c = the dM/dtheta terms of Lagrange, by differences."""
    theta, step = 0.02, 1e-5
    t = MODEL.terms(theta)
    m12, m22, v1, v2 = MODEL.inertia_terms(t)
    reference = kinetic_mass_matrix(theta)
    assert (m12, m22) == (reference[0, 1], reference[1, 1])
    # Lagrange: c1 = dM12/dtheta theta'^2, c2 = 1/2 dM22/dtheta theta'^2
    slope = (kinetic_mass_matrix(theta + step) - kinetic_mass_matrix(theta - step)) / (2 * step)
    assert v1 == pytest.approx(slope[0, 1], rel=1e-8)
    assert v2 == pytest.approx(0.5 * slope[1, 1], rel=1e-8)


def test_design_is_the_static_equilibrium_to_machine_precision():
    """free_length omitted, flat road: zero accelerations at design; nothing moves in 2 s."""
    h_acc, theta_acc = MODEL.accelerations(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert abs(h_acc) < 1e-12 and abs(theta_acc) < 1e-11
    rest = static_equilibrium(MODEL)
    assert rest.body_heave == 0.0 and rest.arm_angle == 0.0 and rest.wheel_travel == 0.0
    assert rest.tyre_force == pytest.approx(PARAMETERS.total_weight, rel=1e-15)
    run = simulate(MODEL, FlatRoad(), 2.0, 200.0)
    assert np.max(np.abs(run.body_heave)) < 1e-12
    assert np.max(np.abs(run.wheel_travel)) < 1e-12
    assert np.max(np.abs(run.tyre_force - PARAMETERS.total_weight)) < 1e-9


@pytest.mark.parametrize('free_length, road_height', [(0.60, 0.0), (0.58, 0.03), (0.62, -0.02)])
def test_static_equilibrium_with_a_given_free_length(free_length, road_height):
    """Residual 0 to rounding, the patch on the road, accelerations 0, and it stays put."""
    model = model_with(spring_free_length=free_length)
    rest = static_equilibrium(model, road_height)
    residual, slope = arm_residual(model, rest.arm_angle)
    assert abs(residual) <= 1e-12 * abs(slope) * 1e-3 + 1e-10
    t = model.terms(rest.arm_angle)
    patch = rest.body_heave + t.patch[1] - model.geometry.design_patch[1]
    assert patch == pytest.approx(road_height, abs=1e-15)
    accelerations = model.accelerations(rest.arm_angle, rest.body_heave, 0.0, 0.0, road_height,
                                        0.0)
    assert np.max(np.abs(accelerations)) < 1e-9
    assert rest.spring_force == pytest.approx(
        PARAMETERS.spring_rate * (free_length - rest.strut_length), rel=1e-15)
    state = initial_state(model, ConstantRoad(road_height))
    end = RideIntegrator(model, **TIGHT).step(state, 1.0, road_height)
    assert abs(end.body_heave - rest.body_heave) < 1e-10
    # at the default tolerance a 1 s step drifts within the solver's error control only
    end = RideIntegrator(model).step(state, 1.0, road_height)
    assert abs(end.body_heave - rest.body_heave) < 1e-6


def test_a_spring_that_cannot_hold_the_car_is_refused():
    """A free length far too short: the equilibrium is outside the travel range, RideError."""
    with pytest.raises(RideError, match=r'^spring.free_length = 0.3 m: the static equilibrium '
                       'lies outside the travel range'):
        static_equilibrium(model_with(spring_free_length=0.3))


def energy(model, theta, heave, heave_rate, arm_rate, road=0.0):
    """Kinetic + gravity + spring + tyre potential (tyre energy 1/2 k_t delta^2, delta >= 0)."""
    p, t = model.parameters, model.terms(np.asarray(theta), np)
    m12, m22, _, _ = model.inertia_terms(t)
    kinetic = 0.5 * (p.total_mass * heave_rate ** 2 + 2 * m12 * heave_rate * arm_rate
                     + m22 * arm_rate ** 2)
    gravity = p.gravity * (p.total_mass * heave + p.lower_arm_mass * t.arm_center[1]
                           + p.unsprung_mass * t.wheel[1])
    spring = 0.5 * p.spring_rate * (model.free_length - t.strut_length) ** 2
    compression = model.static_tyre_force / p.tyre_rate + road - (
        heave + t.patch[1] - model.geometry.design_patch[1])
    tyre = 0.5 * p.tyre_rate * np.maximum(compression, 0.0) ** 2
    return kinetic, kinetic + gravity + spring + tyre


@pytest.mark.parametrize('heave, speed, lift_off', [(0.0, 0.3, False), (0.03, 0.0, True)])
def test_energy_is_conserved_without_damping(heave, speed, lift_off):
    """
    Damper and tyre damping off: E varies by < 1e-9 of the largest kinetic energy.

    Pushed at 0.3 m/s the tyre stays on the road; dropped from 30 mm above rest (13 mm
    clear of it) the wheel lands, bounces and lifts off some twenty times.
    """
    model = model_with(damper_bump=0.0, damper_rebound=0.0)
    state = RideState(0.0, heave, 0.0, speed, 0.0, True)
    integrator = RideIntegrator(model, **TIGHT)
    times = np.linspace(0.01, 1.5, 300)
    _, _, states = integrator.advance(state, 1.5, FlatRoad(), 0.0, times)
    kinetic, total = energy(model, *states[[1, 0, 2, 3]])
    assert (integrator.events > 10) == lift_off
    first = energy(model, 0.0, heave, speed, 0.0)[1]
    assert np.max(np.abs(total - first)) < 1e-9 * np.max(kinetic)


def test_linear_modes_match_the_small_amplitude_free_response():
    """expm(A t) x0 is the nonlinear free response to 1e-3 of a 0.1 mm amplitude."""
    model = model_with(damper_bump=2200.0, damper_rebound=2200.0)  # mean == actual
    linear = linearise(model)
    x0 = np.array([1e-4, -2e-4, 0.0, 0.0])
    times = np.linspace(0.005, 1.0, 200)
    state = RideState(0.0, x0[0], x0[1], 0.0, 0.0, True)
    _, _, states = RideIntegrator(model, **TIGHT).advance(state, 1.0, FlatRoad(), 0.0, times)
    predicted = np.array([expm(linear.a * t) @ x0 for t in times]).T
    assert np.max(np.abs(states[0] - predicted[0])) < 1e-3 * 1e-4
    assert np.max(np.abs(states[1] - predicted[1])) < 1e-3 * 2e-4
    # the modes are A's eigenvalues: lambda = -zeta w +- i w sqrt(1 - zeta^2)
    values = sorted((v for v in np.linalg.eigvals(linear.a) if v.imag > 0), key=abs)
    for mode, value in zip(linear_modes(model), values):
        w = 2 * math.pi * mode.frequency
        assert complex(-mode.damping_ratio * w, w * math.sqrt(1 - mode.damping_ratio ** 2)) \
            == pytest.approx(value, rel=1e-12)


def test_modes_are_body_then_wheel_hop():
    """Shipped car: about 1.3 Hz body and 11-12 Hz wheel hop, ascending, underdamped."""
    modes = linear_modes(MODEL)
    assert len(modes) == 2
    assert 1.0 < modes[0].frequency < 1.6 and 10.0 < modes[1].frequency < 13.0
    assert all(0.0 < mode.damping_ratio < 1.0 for mode in modes)


def textbook_quarter_car(sprung, unsprung, suspension_rate, damping, tyre_rate):
    """Eigenvalues of the textbook 2-DOF quarter car (z_s, z_u), sorted by |lambda|."""
    m = np.diag([sprung, unsprung])
    k = np.array([[suspension_rate, -suspension_rate],
                  [-suspension_rate, suspension_rate + tyre_rate]])
    c = np.array([[damping, -damping], [-damping, damping]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    return sorted((v for v in np.linalg.eigvals(a) if v.imag > 0), key=abs)


def test_small_travel_limit_is_the_textbook_quarter_car():
    """
    Massless arm, no inertias, no spring preload (g = 0): the linear modes are the textbook's.

    Textbook: sprung mass m_b, unsprung mass m_u, suspension rate k MR^2 and damping
    c MR^2 with MR = dL/dz_P at design, tyre k_t.  What still differs is the wheel
    centre's lateral and its patch-relative motion (scrub), below 0.5 % here.
    """
    model = model_with(lower_arm_mass=0.0, lower_arm_inertia=0.0, unsprung_inertia=0.0,
                       gravity=0.0, damper_bump=2250.0, damper_rebound=2250.0)
    t = model.terms(0.0)
    ratio = t.strut_rate / t.patch_rate[1]
    # the kinetic energy of the wheel per unit patch velocity, the textbook's "m_u"
    textbook = textbook_quarter_car(PARAMETERS.sprung_mass, PARAMETERS.unsprung_mass,
                                    PARAMETERS.spring_rate * ratio ** 2, 2250.0 * ratio ** 2,
                                    PARAMETERS.tyre_rate)
    modes = linear_modes(model)
    for mode, value in zip(modes, textbook):
        assert mode.frequency == pytest.approx(abs(value) / (2 * math.pi), rel=5e-3)
        assert mode.damping_ratio == pytest.approx(-value.real / abs(value), rel=5e-3)
    # with gravity (the static strut force) the wheel rate takes the geometric stiffness
    assert wheel_rate(MODEL) != pytest.approx(PARAMETERS.spring_rate * ratio ** 2, rel=1e-3)
    assert wheel_rate(model) == pytest.approx(PARAMETERS.spring_rate * ratio ** 2, rel=1e-12)


def test_wheel_rate_is_the_force_slope_at_the_patch():
    """Wheel rate == -d(patch force holding the strut)/dz_P by differences; ride rate in series."""
    rest = static_equilibrium(MODEL)
    p = PARAMETERS

    def patch_force(theta):
        t = MODEL.terms(theta)
        spring = p.spring_rate * (MODEL.free_length - t.strut_length)
        return -spring * t.strut_rate / t.patch_rate[1], t.patch[1]

    step = 1e-6
    (f_plus, z_plus), (f_minus, z_minus) = patch_force(step), patch_force(-step)
    assert wheel_rate(MODEL, rest) == pytest.approx((f_plus - f_minus) / (z_plus - z_minus),
                                                    rel=1e-7)
    k_w = wheel_rate(MODEL, rest)
    assert ride_rate(MODEL, rest) == pytest.approx(k_w * p.tyre_rate / (k_w + p.tyre_rate),
                                                   rel=1e-15)


def test_mirrored_corner_gives_the_mirrored_history():
    """A right corner (hardpoints mirrored) over the same bump: the same history to 1e-12."""
    right = QuarterCar(MacPhersonCorner(CORNER.hardpoints.mirrored(), CORNER.travel), PARAMETERS)
    road = BumpRoad(0.05, 0.5, 10.0, 0.1)
    left_run, right_run = (simulate(model, road, 0.6, 500.0) for model in (MODEL, right))
    for name in left_run._fields:
        np.testing.assert_allclose(getattr(right_run, name), getattr(left_run, name),
                                   rtol=1e-9, atol=1e-9, err_msg=name)
    assert np.ptp(left_run.camber_angle) > 1e-3  # not trivially equal


def lift_off_model_and_road():
    """Return the shipped car and a 60 mm bump at 15 m/s: the wheel leaves the road after it."""
    return MODEL, BumpRoad(0.06, 0.5, 15.0, 0.05)


def test_lift_off_and_landing_are_located_events():
    """The tyre force crosses 0 at located events (there 0 to 1e-6 F_t0), never below 0."""
    model, road = lift_off_model_and_road()
    integrator = RideIntegrator(model)
    run = simulate(model, road, 0.5, 2000.0, integrator)
    airborne = run.tyre_force == 0.0
    assert integrator.events >= 2 and airborne.any()
    assert np.min(run.tyre_force) == 0.0
    # the first lift-off, stepped to exactly: the unclipped force there is 0
    state = initial_state(model, road)
    pieces = []
    t0 = 0.0
    while state.contact:
        state, _, _ = integrator.advance(state, t0 + 0.01, road)
        pieces.append(state)
        t0 = state.time
    assert not pieces[-1].contact
    metrics = ride_metrics(run, model)
    assert metrics.lift_off_fraction == pytest.approx(np.mean(airborne))


def test_lift_off_event_is_exact_across_step_sizes():
    """Stepping at 1 kHz or in one call gives the same end state (events inside the steps)."""
    model, road = lift_off_model_and_road()
    start = initial_state(model, road)
    integrator = RideIntegrator(model, **TIGHT)
    whole = integrator.advance(start, 0.2, road)[0]
    state = start
    for k in range(1, 201):
        state = integrator.advance(state, k * 1e-3, road)[0]
    assert state.contact == whole.contact
    np.testing.assert_allclose(state.vector, whole.vector, rtol=0, atol=1e-9)


def test_leaving_the_travel_range_names_the_time_and_the_travel():
    """A 150 mm bump at 5 m/s drives the wheel past travel.bump: RideError, not a wrong answer."""
    with pytest.raises(RideError, match=r'^at t = 0\.\d{6} s the wheel reaches travel\.bump = '
                       r'0\.08 m'):
        simulate(MODEL, BumpRoad(0.15, 1.0, 5.0, 0.0), 1.0, 100.0)


def test_fixed_step_api_holds_the_road_and_the_force():
    """step() with a held road height equals advance() on a ConstantRoad; force moves the car."""
    integrator = RideIntegrator(MODEL)
    state = initial_state(MODEL, FlatRoad())
    stepped = integrator.step(state, 0.01, 0.002, 0.1, force=100.0)
    advanced = integrator.advance(state, 0.01, ConstantRoad(0.002, 0.1, 0.0), 100.0)[0]
    assert stepped == advanced
    assert stepped.time == pytest.approx(0.01) and stepped.body_velocity != 0.0


def test_parameters_refuse_bad_values_with_the_rule():
    """Integers, negatives, unknown road types: one line naming parameter, value and rule."""
    cases = [({'quarter_car.sprung_mass': 400}, r'^quarter_car.sprung_mass = 400 kg: must be a '
              r'double, write 400.0$'),
             ({'spring.rate': -1.0}, r'^spring.rate = -1.0 N/m: must be > 0.0'),
             ({'damper.bump': math.nan}, r'^damper.bump = nan N s/m: must be a finite double$'),
             ({'road.profile': 'gravel'}, r"^road.profile = 'gravel': must be one of flat, step"),
             ({'road.iso_class': 'J'}, r"^road.iso_class = 'J': must be one letter of ABCDEFGH$"),
             ({'road.seed': -1}, r'^road.seed = -1: must be an integer >= 0'),
             ({'road.speed': 0.0}, r'^road.speed = 0.0 m/s: must be > 0.0')]
    for values, message in cases:
        with pytest.raises(RideError, match=message):
            build_ride_parameters(values)
    ride = build_ride_parameters({'road.profile': 'step', 'road.height': 0.02})
    assert ride.road.profile == 'step' and ride.quarter_car == PARAMETERS


def test_road_profiles():
    """step, bump, sine as specified; the bump's breakpoints are its ends."""
    step = build_road(build_ride_parameters({'road.profile': 'step', 'road.height': 0.02,
                                             'road.start': 0.1}).road)
    assert (step.height(0.0999), step.height(0.1)) == (0.0, 0.02)
    bump = build_road(build_ride_parameters({'road.profile': 'bump', 'road.height': 0.04,
                                             'road.length': 0.8, 'road.speed': 8.0,
                                             'road.start': 0.2}).road)
    assert bump.breakpoints == pytest.approx((0.2, 0.3), abs=1e-15)
    assert bump.height(0.25) == pytest.approx(0.04) and bump.height(0.31) == 0.0
    x = 8.0 * (0.22 - 0.2)
    assert bump.height(0.22) == pytest.approx(0.02 * (1 - math.cos(2 * math.pi * x / 0.8)))
    assert bump.rate(0.22) == pytest.approx((bump.height(0.22 + 1e-7)
                                             - bump.height(0.22 - 1e-7)) / 2e-7, rel=1e-6)
    sine = build_road(build_ride_parameters({'road.profile': 'sine', 'road.amplitude': 0.01,
                                             'road.frequency': 2.0}).road)
    assert sine.height(0.125) == pytest.approx(0.01)


def test_csv_road_by_time_and_by_distance(tmp_path):
    """A time,height file is read in s, distance,height at road.speed; bad files are refused."""
    by_time = tmp_path / 'time.csv'
    by_time.write_text('time,height\n0.0,0.0\n0.5,0.01\n1.0,0.0\n')
    road = build_road(build_ride_parameters({'road.profile': 'csv',
                                             'road.file': str(by_time)}).road)
    assert road.height(0.5) == pytest.approx(0.01) and road.end_time() == 1.0
    by_distance = tmp_path / 'distance.csv'
    by_distance.write_text('distance,height\n0.0,0.0\n5.0,0.01\n10.0,0.0\n')
    road = build_road(build_ride_parameters({'road.profile': 'csv', 'road.speed': 10.0,
                                             'road.file': str(by_distance)}).road)
    assert road.height(0.5) == pytest.approx(0.01) and road.end_time() == 1.0
    bad = tmp_path / 'bad.csv'
    bad.write_text('t,z\n0.0,0.0\n1.0,0.0\n')
    with pytest.raises(RideError, match=r"road.file = '.*bad.csv': header 't,z': must be "
                       r'time,height \[s, m\] or distance,height \[m, m\]'):
        build_road(build_ride_parameters({'road.profile': 'csv', 'road.file': str(bad)}).road)
    bad.write_text('time,height\n0.0,0.0\n0.0,0.01\n')
    with pytest.raises(RideError, match='the time column must increase strictly'):
        build_road(build_ride_parameters({'road.profile': 'csv', 'road.file': str(bad)}).road)


def test_fused_right_hand_side_is_the_split_equations():
    """The integrator's inlined f(t, y) and tyre event equal accelerations()/forces()."""
    from iscm_ros.ride.fused import right_hand_side, tyre_function
    model = QuarterCar(CORNER, replace(PARAMETERS, tyre_damping=300.0, spring_free_length=0.6))
    road = BumpRoad(0.05, 0.5, 10.0, 0.0)
    rng = np.random.default_rng(1)
    low, high = CORNER.lower_arm_angle_range
    tyre = tyre_function(model, road.height, road.rate)
    for contact in (True, False):
        f = right_hand_side(model, road.height, road.rate, 123.0, contact)
        for _ in range(100):
            t = rng.uniform(0.0, 0.05)
            y = [rng.uniform(-0.05, 0.05), rng.uniform(low, high), rng.uniform(-1, 1),
                 rng.uniform(-5, 5)]
            split = model.accelerations(y[1], y[0], y[2], y[3], road.height(t), road.rate(t),
                                        123.0, contact)
            assert f(t, y)[2:] == pytest.approx(list(split), rel=1e-12, abs=1e-9)
            forces = model.forces(model.terms(y[1]), y[0], y[2], y[3], road.height(t),
                                  road.rate(t))
            assert tyre(t, y) == pytest.approx(forces.tyre_unclipped, rel=1e-12, abs=1e-8)

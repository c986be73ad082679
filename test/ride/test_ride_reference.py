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
iscm_ros.ride against an independent formulation: Newton-Euler with constraint forces.

ride_reference.NewtonEulerQuarterCar shares nothing with the library but the corner's
hardpoints and the parameters: seven body coordinates, five joint constraints, Lagrange
multipliers, its own strut and tyre measurement, DOP853 at rtol 1e-12.  The library at
its default tolerance must be within the issue's bounds of it (positions <= 1e-6 m,
forces <= 1e-5 F_t0); at tight tolerance much closer (the equations are the same).
"""

from iscm_ros.ride import (history, initial_state, QuarterCar, QuarterCarParameters,
                           RideIntegrator, simulate)
from iscm_ros.ride.road import BumpRoad, iso8608_road
from iscm_ros.suspension import MacPhersonCorner
import numpy as np
import pytest
from ride_cases import shipped_corner, TIGHT
from ride_reference import NewtonEulerQuarterCar

CORNER = shipped_corner()
PARAMETERS = QuarterCarParameters(tyre_damping=200.0)


def run_both(model, road, end, rate, integrator, reference_rtol=1e-12):
    """Library and reference from rest over ``road``: (heave, travel, length, strut, tyre)."""
    times = np.arange(1, int(round(end * rate)) + 1) / rate
    start = initial_state(model, road)
    _, _, states = integrator.advance(start, end, road, 0.0, times)
    library = history(model, road, times, states)
    reference = NewtonEulerQuarterCar(model.corner, model.parameters, model.free_length)
    x0 = reference.configuration(start.body_heave, model.corner.points(start.arm_angle))
    assert np.max(np.abs(reference.constraints(x0))) < 1e-12
    ref_times, ref_states = reference.simulate(x0, np.zeros(7), road, end, times,
                                               rtol=reference_rtol, atol=1e-13)
    np.testing.assert_array_equal(ref_times, times)
    rates = np.array([road.rate(t) for t in times])
    expected = reference.outputs(ref_states, road.heights(times), rates)
    got = np.array([library.body_heave, library.wheel_travel, library.strut_length,
                    library.strut_force, library.tyre_force])
    return got, expected, library


def errors(got, expected, model):
    """Largest position error [m] (heave, travel, length) and force error / F_t0."""
    position = np.max(np.abs(got[:3] - expected[:3]))
    force = np.max(np.abs(got[3:] - expected[3:])) / model.static_tyre_force
    return position, force


@pytest.mark.parametrize('mirrored', [False, pytest.param(True, marks=pytest.mark.slow)])
def test_bump_with_lift_off_matches_newton_euler(mirrored):
    """A 60 mm bump at 15 m/s that lifts the wheel: default tolerance within the bounds."""
    hardpoints = CORNER.hardpoints.mirrored() if mirrored else CORNER.hardpoints
    model = QuarterCar(MacPhersonCorner(hardpoints, CORNER.travel), PARAMETERS)
    road = BumpRoad(0.06, 0.5, 15.0, 0.05)
    got, expected, library = run_both(model, road, 0.3, 1000.0, RideIntegrator(model),
                                      reference_rtol=1e-10)
    assert np.count_nonzero(library.tyre_force == 0.0) > 10  # it did lift off
    position, force = errors(got, expected, model)
    assert position <= 1e-6 and force <= 1e-5, (position, force)


@pytest.mark.slow
def test_tight_tolerance_agrees_to_rounding():
    """Both at tight tolerance: the two formulations agree to 1e-9 m and 1e-8 F_t0."""
    model = QuarterCar(CORNER, PARAMETERS)
    road = BumpRoad(0.06, 0.5, 15.0, 0.05)
    got, expected, _ = run_both(model, road, 0.3, 500.0, RideIntegrator(model, **TIGHT))
    position, force = errors(got, expected, model)
    assert position <= 1e-9 and force <= 1e-8, (position, force)


@pytest.mark.slow
def test_ten_seconds_of_iso_road_within_the_bounds():
    """
    10 s of ISO 8608 class C at 20 m/s, default tolerance: within 1e-6 m and 1e-5 F_t0.

    The converged solution is the library's own at tight tolerance (DOP853, rtol 1e-12):
    the Newton-Euler reference agrees with it to 7e-13 m on the bump above and within
    1e-9 m on 0.25 s of this road (test_short_iso_road_matches_newton_euler, slow), but
    its Python DAE would need some 40 min for 10 s.
    """
    model = QuarterCar(CORNER, PARAMETERS)
    road = iso8608_road('C', 20.0, 1)
    default = simulate(model, road, 10.0, 1000.0)
    converged = simulate(model, road, 10.0, 1000.0, RideIntegrator(model, **TIGHT))
    fields = ('body_heave', 'wheel_travel', 'strut_length', 'strut_force', 'tyre_force')
    got = np.array([getattr(default, name) for name in fields])
    expected = np.array([getattr(converged, name) for name in fields])
    position, force = errors(got, expected, model)
    assert position <= 1e-6 and force <= 1e-5, (position, force)


@pytest.mark.slow
@pytest.mark.long  # ~100 s of pure-Python Newton-Euler on a loaded 2-core host: on demand
def test_short_iso_road_matches_newton_euler():
    """0.25 s of the ISO road against Newton-Euler: default within the bounds, tight to 1e-9."""
    model = QuarterCar(CORNER, PARAMETERS)
    road = iso8608_road('C', 20.0, 1)
    got, expected, _ = run_both(model, road, 0.25, 1000.0, RideIntegrator(model),
                                reference_rtol=1e-11)
    position, force = errors(got, expected, model)
    assert position <= 1e-6 and force <= 1e-5, (position, force)
    tight = run_both(model, road, 0.25, 1000.0, RideIntegrator(model, **TIGHT),
                     reference_rtol=1e-11)
    position, force = errors(*tight[:2], model)
    assert position <= 1e-9 and force <= 1e-7, (position, force)

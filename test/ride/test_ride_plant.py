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

"""The fixed-step plant against the library's adaptive, event-located history."""

import math
import os

from iscm_ros.parameters import load_parameter_file
from iscm_ros.parameters.corner import build_corner_config
from iscm_ros.ride import (build_ride_parameters, build_road, QuarterCar, RideIntegrator,
                           simulate, static_equilibrium)
from iscm_ros.ride.plant import RidePlant
from iscm_ros.ride.road import BumpRoad, FlatRoad, SineRoad
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CONFIG = f'{REPO}/config/quarter_car.yaml'


def model_of(**changes):
    values = load_parameter_file(CONFIG, node_name='macpherson_node')
    values.update(changes)
    corner = build_corner_config(values).corner
    return QuarterCar(corner, build_ride_parameters(values).quarter_car), values


def run_plant(model, road, step, duration, force=lambda state: 0.0):
    plant = RidePlant(model, road, step)
    rows = [plant.output()]
    for k in range(1, int(round(duration / step)) + 1):
        assert plant.advance_to(k * step, force) == 1
        rows.append(plant.output())
    return plant, rows


#: The library integrated to convergence: the reference both are held to.
TIGHT = {'rtol': 1e-10, 'atol': [1e-12] * 4}


@pytest.mark.parametrize('road', [BumpRoad(0.05, 0.5, 20.0, 0.1), SineRoad(0.01, 3.0)],
                         ids=['bump', 'sine'])
def test_no_command_reproduces_the_library_history(road):
    model, _ = model_of()
    step = 0.001
    plant, rows = run_plant(model, road, step, 1.0)
    history = simulate(model, road, 1.0, 1.0 / step,
                       integrator=RideIntegrator(model, **TIGHT))
    heave = np.array([row.body_heave for row in rows])
    tyre = np.array([row.tyre_force for row in rows])
    assert np.max(np.abs(heave - history.body_heave)) < 1e-6
    assert np.max(np.abs(tyre - history.tyre_force)) < 1e-6 * model.parameters.tyre_rate
    if isinstance(road, BumpRoad):  # this bump throws the wheel off the road
        assert np.min(history.tyre_force) == 0.0 and np.min(tyre) == 0.0
        assert plant.exact_steps >= 2  # lift-off and landing, located inside their steps
    assert plant.failure is None


def test_a_constant_force_moves_the_rest_to_the_library_equilibrium():
    model, _ = model_of()
    force = 1500.0
    plant, _ = run_plant(model, FlatRoad(), 0.001, 10.0, lambda state: force)
    rest = static_equilibrium(model, 0.0, force)
    assert plant.state.body_heave == pytest.approx(rest.body_heave, abs=1e-7)
    assert plant.state.arm_angle == pytest.approx(rest.arm_angle, abs=1e-7)
    assert rest.body_heave - static_equilibrium(model).body_heave > 1e-3


def test_leaving_the_travel_range_holds_the_last_valid_state():
    model, _ = model_of()
    plant = RidePlant(model, FlatRoad(), 0.001)
    steps = plant.advance_to(3.0, lambda state: 60000.0)
    assert plant.failure is not None and 'travel.' in plant.failure
    held = plant.state
    low, high = model.corner.lower_arm_angle_range
    assert low <= held.arm_angle <= high and steps == 0
    assert plant.advance_to(4.0, lambda state: 0.0) == 0 and plant.state == held
    assert all(math.isfinite(v) for v in plant.output()[:-1])


def test_a_spring_change_keeps_the_state():
    model, values = model_of()
    road = build_road(build_ride_parameters(values).road)
    plant = RidePlant(model, road, 0.001)
    plant.advance_to(0.2, lambda state: 0.0)
    before = plant.state
    softer, _ = model_of(**{'spring.rate': 20000.0})
    plant.set_model(softer)
    assert plant.state == before
    plant.advance_to(0.201, lambda state: 0.0)
    assert abs(plant.state.body_heave - before.body_heave) < 1e-5


def test_the_fused_right_hand_side_is_the_library_one():
    from iscm_ros.ride.fused import FusedRhs
    model, _ = model_of(**{'tyre.damping': 300.0})
    rhs = FusedRhs(model)
    low, high = model.corner.lower_arm_angle_range
    rng = np.random.default_rng(3)
    for _ in range(500):
        theta = float(rng.uniform(low, high))
        h, hv, av, r, rr, force = (float(v) for v in rng.normal(0.0, [0.05, 0.5, 5.0, 0.02,
                                                                      0.5, 1000.0]))
        for contact in (True, False, None):
            expected = model.accelerations(theta, h, hv, av, r, rr, force, contact)
            got = rhs(theta, h, hv, av, r, rr, force, contact)
            assert got == pytest.approx(expected, rel=1e-12, abs=1e-9)
        terms = model.terms(theta)
        forces = model.forces(terms, h, hv, av, r, rr, force)
        values = rhs.evaluate(theta, h, hv, av, r, rr, force, None)
        assert values[2:] == pytest.approx((forces.tyre, forces.tyre_unclipped, forces.strut),
                                           rel=1e-12, abs=1e-9)
        assert rhs.strut_rate(theta) == pytest.approx(terms.strut_rate, rel=1e-12)

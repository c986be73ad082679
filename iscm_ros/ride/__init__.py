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
Ride dynamics: a MacPherson quarter car on the exact corner kinematics, ROS-free.

Two degrees of freedom, body heave h and lower-arm angle theta (the corner's
``lower_arm_angle``, relative to the body); the equations of motion come from the
corner's closed form and its analytic derivatives (docs/ride.md).  Imports only
:mod:`iscm_ros.suspension` (and numpy/scipy).

Building a model::

    from iscm_ros.ride import QuarterCar, QuarterCarParameters, build_ride_parameters
    ride = build_ride_parameters(flat_values)        # quarter_car.*, spring.*, ... road.*
    model = QuarterCar(corner, ride.quarter_car)     # corner: a MacPhersonCorner
    road = build_road(ride.road)

A whole run (what ``iscm-ride`` does)::

    history = simulate(model, road, duration, rate)  # RideHistory, t = k / rate
    rest = static_equilibrium(model)                 # StaticEquilibrium
    modes = linear_modes(model)                      # [Mode(frequency, damping_ratio)]
    numbers = ride_metrics(history, model)           # RideMetrics

Stepping in real time (a node at a fixed step with a sampled road height and an
external strut force, positive extending, held over each step)::

    integrator = RideIntegrator(model)               # rtol/atol/method/max_step keywords;
                                                     # default LSODA, rtol 1e-7 (docs/ride.md)
    state = initial_state(model, road_or_ConstantRoad(r0))   # RideState at rest
    state = integrator.step(state, dt, road_height, road_rate=0.0, force=0.0)
    # or, with any Road and samples inside the interval:
    state, times, states = integrator.advance(state, t_end, road, force, sample_times)
    outputs = history(model, road, times, states)    # RideHistory of those samples

``RideState(time, body_heave, arm_angle, body_velocity, arm_rate, contact)`` is
immutable; ``step``/``advance`` locate lift-off and landing inside the interval and
restart there (exact across them) and raise :class:`RideError` (a ``ValueError``; one
line naming the time and ``travel.bump``/``travel.rebound``) when the wheel leaves the
corner's travel range.  ``model.forces(model.terms(theta), h, h', theta', r, r', F)``
gives the spring, damper, strut and tyre forces of a state.
"""

from iscm_ros.ride.dynamics import Forces, QuarterCar
from iscm_ros.ride.params import (build_ride_parameters, QuarterCarParameters, RIDE_PARAMETERS,
                                  RideError, RideParameters, RoadSpec, unknown_ride_parameters)
from iscm_ros.ride.road import (build_road, check_covers, ConstantRoad, FlatRoad, Road)
from iscm_ros.ride.simulate import (history, HISTORY_FIELDS, initial_state, RideHistory,
                                    RideIntegrator, RideState, simulate)
from iscm_ros.ride.static import static_equilibrium, StaticEquilibrium

__all__ = [
    'build_ride_parameters', 'build_road', 'check_covers', 'ConstantRoad', 'FlatRoad',
    'Forces', 'history', 'HISTORY_FIELDS', 'initial_state', 'QuarterCar',
    'QuarterCarParameters', 'RIDE_PARAMETERS', 'RideError', 'RideHistory', 'RideIntegrator',
    'RideParameters', 'RideState', 'Road', 'RoadSpec', 'simulate', 'static_equilibrium',
    'StaticEquilibrium', 'unknown_ride_parameters',
]

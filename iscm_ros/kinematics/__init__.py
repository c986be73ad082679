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

"""The ISCM maths, pure, ROS-free: geometry, closed form + inverse, limits, timeline, multibody."""

from iscm_ros.kinematics.closed_form import (crank_motion, loop_closure_residual, MechanismState,
                                             solve_state, solve_states, STATE_FIELDS, TWO_PI,
                                             wrap_angle)
from iscm_ros.kinematics.crank_timeline import CrankTimeline, TickClock
from iscm_ros.kinematics.geometry import (ASSEMBLY_BRANCHES, check_length, Geometry, GeometryError,
                                          MAX_LENGTH, MIN_COUPLER_FRACTION, MIN_LENGTH,
                                          validate_geometry)
from iscm_ros.kinematics.inverse import (CouplerLengthError, crank_angle_from_coupler_length,
                                         crank_angles_from_coupler_lengths, CRANK_SIDES,
                                         crank_velocities_from_coupler_velocities,
                                         crank_velocity_from_coupler_velocity,
                                         UNOBSERVABLE_SINE)
from iscm_ros.kinematics.limits import Extreme, limit_positions, LimitPositions

__all__ = [
    'ASSEMBLY_BRANCHES', 'check_length', 'CouplerLengthError', 'crank_angle_from_coupler_length',
    'crank_angles_from_coupler_lengths', 'CRANK_SIDES', 'crank_velocities_from_coupler_velocities',
    'crank_velocity_from_coupler_velocity', 'CrankTimeline', 'crank_motion', 'Extreme',
    'Geometry', 'GeometryError', 'limit_positions', 'LimitPositions', 'loop_closure_residual',
    'MAX_LENGTH', 'MechanismState', 'MIN_COUPLER_FRACTION', 'MIN_LENGTH', 'solve_state',
    'solve_states', 'STATE_FIELDS', 'TickClock', 'TWO_PI', 'UNOBSERVABLE_SINE',
    'validate_geometry',
    'wrap_angle',
]

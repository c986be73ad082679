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
What macpherson_node publishes for one corner state: :class:`CornerSample` and its solve.

The sample of a corner state moving at a wheel-travel rate (:func:`corner_sample`, the
chain rule: the strut turns with the knuckle, at -camber_gain per metre of travel, and
shortens at motion_ratio), the check before it is published (:func:`is_publishable`), and
its place on the state topics (JointState fields, the Float64 topics' derivative orders).
Shared by the shaker, the followed joint and the road plant (:mod:`.ride_plant`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from iscm_ros.interface import MACPHERSON_FLOAT_TOPICS
from iscm_ros.suspension import CornerState, MacPhersonCorner

#: A solve whose wheel travel misses the shaker's by more than this [m] is never published.
TRAVEL_TOLERANCE = 1e-12


class CornerSample(NamedTuple):
    """What one tick publishes: the joints, their velocities and the corner outputs (SI)."""

    lower_arm_angle: float
    strut_top_angle: float
    strut_length: float
    lower_arm_velocity: float
    strut_top_velocity: float
    strut_velocity: float
    wheel_travel: float
    motion_ratio: float
    camber_angle: float
    camber_gain: float
    half_track: float
    roll_center_height: float
    kingpin_inclination: float
    scrub_radius: float


#: CornerSample fields of JointState position and velocity, in joint order.
JOINT_POSITION_FIELDS = ('lower_arm_angle', 'strut_top_angle', 'strut_length')
JOINT_VELOCITY_FIELDS = ('lower_arm_velocity', 'strut_top_velocity', 'strut_velocity')
#: Float64 topics that are time derivatives (left out until the rate is known); the rest,
#: motion_ratio and camber_gain included (derivatives over the travel), are positions.
FLOAT_TOPIC_ORDERS = {topic: int(topic == 'strut_velocity') for topic in MACPHERSON_FLOAT_TOPICS}


def corner_sample(corner: MacPhersonCorner, design_camber: float, state: CornerState,
                  travel_velocity: float) -> CornerSample:
    """Return the sample of ``state`` moving at ``travel_velocity`` [m/s] (chain rule)."""
    return CornerSample(
        state.lower_arm_angle, design_camber - state.camber_angle, state.strut_length,
        travel_velocity / corner.wheel_travel_rate(state.lower_arm_angle),
        -state.camber_gain * travel_velocity, -state.motion_ratio * travel_velocity,
        state.wheel_travel, state.motion_ratio, state.camber_angle, state.camber_gain,
        state.half_track, state.roll_center_height, state.kingpin_inclination,
        state.scrub_radius)


def is_publishable(sample: CornerSample, wheel_travel: float) -> bool:
    """Return True when every field is finite and the solve reached the shaker's travel."""
    return all(math.isfinite(value) for value in sample) and (
        abs(sample.wheel_travel - wheel_travel) <= TRAVEL_TOLERANCE)


__all__ = ['corner_sample', 'CornerSample', 'FLOAT_TOPIC_ORDERS', 'is_publishable',
           'JOINT_POSITION_FIELDS', 'JOINT_VELOCITY_FIELDS', 'TRAVEL_TOLERANCE']

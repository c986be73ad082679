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
The points and link directions of one assembled ISCM, from its state (for drawings).

O = (0, 0), C = (L1, 0), A = L2 (cos theta2, sin theta2) and B = C + L4 u with the slider
arm direction u = (cos theta4, sin theta4); the coupler B->A points along
theta3 = theta4 + s pi/2 (s the branch sign).  Scalar :mod:`math`, ROS-free.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from iscm_ros.kinematics.closed_form import MechanismState
from iscm_ros.kinematics.geometry import Geometry

Point = tuple[float, float]


class MechanismPoints(NamedTuple):
    """The four points of the mechanism in the x-y plane [m] and its link directions."""

    o: Point
    """Crank pivot O, the origin."""
    a: Point
    """Crank tip A = L2 (cos theta2, sin theta2)."""
    b: Point
    """Slider arm tip B = C + L4 (cos theta4, sin theta4)."""
    c: Point
    """Slider pivot C = (L1, 0)."""
    slider_direction: Point
    """Unit vector C->B (theta4)."""
    coupler_direction: Point
    """Unit vector B->A (theta3 = theta4 + s pi/2)."""


def mechanism_points(geometry: Geometry, state: MechanismState) -> MechanismPoints:
    """Compute O, A, B, C and the link directions of ``state`` (A from the crank, B from C)."""
    ground = geometry.ground_length
    crank = geometry.crank_length
    offset = geometry.slider_offset
    cos4, sin4 = math.cos(state.slider_angle), math.sin(state.slider_angle)
    sign = geometry.branch_sign
    return MechanismPoints(
        o=(0.0, 0.0),
        a=(crank * math.cos(state.crank_angle), crank * math.sin(state.crank_angle)),
        b=(ground + offset * cos4, offset * sin4),
        c=(ground, 0.0),
        slider_direction=(cos4, sin4),
        coupler_direction=(-sign * sin4, sign * cos4))

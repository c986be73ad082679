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
Limit positions of the ISCM: true extremes and the paper's definition.

True extremes: L3 is smallest at theta2 = 0 and largest at theta2 = pi (both branches);
theta4 is extreme where omega4 = 0 (paper Eq. 16), the crank parallel to the slider arm,
and has no extremes when L2 > L1 (the slider turns fully).  The paper's "limit positions"
(Eq. 22-26, crank collinear with the coupler) are computed too: real configurations, but
not extremes.  Derivation, numbers and errata: docs/kinematics.md, "Limit positions".
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional

from iscm_ros.kinematics.closed_form import solve_state, wrap_angle
from iscm_ros.kinematics.geometry import Geometry

_PARALLEL_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Extreme:
    """A value and the crank angle at which it is reached."""

    value: float
    """The extreme value [m or rad]."""
    crank_angle: float
    """theta2 where it occurs, wrapped to (-pi, pi] [rad]."""


@dataclass(frozen=True)
class LimitPositions:
    """Coupler and slider limits of one geometry."""

    min_coupler_length: Extreme
    max_coupler_length: Extreme
    min_slider_angle: Optional[Extreme]
    """None when the slider turns a full revolution (L2 > L1)."""
    max_slider_angle: Optional[Extreme]
    paper_min_coupler_length: Optional[Extreme]
    """Paper Eq. 22, 26 (crank angle alpha); None where undefined."""
    paper_max_coupler_length: Optional[Extreme]
    """Paper Eq. 23, 26 (crank angle phi = alpha + pi); None where undefined."""


def _slider_extremes(geometry: Geometry
                     ) -> tuple[Optional[Extreme], Optional[Extreme]]:
    ground = geometry.ground_length
    crank = geometry.crank_length
    offset = geometry.slider_offset
    minimum = maximum = None
    for cosine in ((crank - offset) / ground, (crank + offset) / ground):
        if abs(cosine) > 1.0:
            continue
        for crank_angle in (math.acos(cosine), -math.acos(cosine)):
            state = solve_state(geometry, crank_angle, 1.0, 0.0)
            if abs(state.slider_angular_velocity) > _PARALLEL_TOLERANCE:
                continue  # a root of the other branch
            extreme = Extreme(state.slider_angle, wrap_angle(crank_angle))
            if state.slider_angular_acceleration < 0.0:
                maximum = extreme
            else:
                minimum = extreme
    return minimum, maximum


def limit_positions(geometry: Geometry) -> LimitPositions:
    """Compute the true limits and the paper's limit positions of ``geometry``."""
    ground = geometry.ground_length
    offset = geometry.slider_offset
    min_slider, max_slider = _slider_extremes(geometry)
    paper_min = paper_max = None
    if offset < ground:
        # The 'negative' branch is the mirror image (y -> -y) of the paper's.
        alpha = geometry.branch_sign * math.asin(offset / ground)
        tangent = math.sqrt(ground * ground - offset * offset)
        paper_max = Extreme(tangent + geometry.crank_length,
                            wrap_angle(alpha + math.pi))
        if tangent > geometry.crank_length:
            paper_min = Extreme(tangent - geometry.crank_length, alpha)
    return LimitPositions(
        min_coupler_length=Extreme(geometry.min_coupler_length, 0.0),
        max_coupler_length=Extreme(geometry.max_coupler_length, math.pi),
        min_slider_angle=min_slider,
        max_slider_angle=max_slider,
        paper_min_coupler_length=paper_min,
        paper_max_coupler_length=paper_max,
    )

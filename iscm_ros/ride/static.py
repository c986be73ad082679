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
Static equilibrium of the quarter car on a road height, at rest.

At rest the heave equation reads F_t = total weight = F_t0, so the contact patch sits
at the road height (z_P - z_P0 = r); the arm equation

    R(theta) = -g (m_a G_z' + m_u W_z') + (k (L_free - L) + F_ext) L' + F_t0 P_z' = 0

does not involve h and is solved by Newton on its analytic derivative (bracketed by
the travel range), then h = r - (P_z(theta) - P_z0).  With ``spring.free_length``
omitted, R(0) = 0 to rounding: the design is the equilibrium.  ROS-free.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.params import RideError

MAX_NEWTON_STEPS = 50


class StaticEquilibrium(NamedTuple):
    """The quarter car at rest (SI; forces positive extending / up)."""

    body_heave: float
    arm_angle: float
    wheel_travel: float
    strut_length: float
    spring_force: float
    tyre_force: float


def arm_residual(model: QuarterCar, theta: float, force: float = 0.0) -> tuple[float, float]:
    """Return R(theta) [N m/rad] and dR/dtheta of the arm's static equation."""
    p = model.parameters
    t = model.terms(theta)
    strut = p.spring_rate * (model.free_length - t.strut_length) + force
    gravity = p.gravity
    residual = (-gravity * (p.lower_arm_mass * t.arm_center_rate[1]
                            + p.unsprung_mass * t.wheel_rate[1])
                + strut * t.strut_rate + model.static_tyre_force * t.patch_rate[1])
    slope = (-gravity * (p.lower_arm_mass * t.arm_center_curvature[1]
                         + p.unsprung_mass * t.wheel_curvature[1])
             - p.spring_rate * t.strut_rate ** 2 + strut * t.strut_curvature
             + model.static_tyre_force * t.patch_curvature[1])
    return residual, slope


def static_equilibrium(model: QuarterCar, road_height: float = 0.0,
                       force: float = 0.0) -> StaticEquilibrium:
    """
    Solve the equilibrium on a road at ``road_height`` [m] with actuator ``force`` [N].

    Raises :class:`RideError` when it lies outside the corner's travel range.
    """
    low, high = model.corner.lower_arm_angle_range
    theta = 0.0
    for _ in range(MAX_NEWTON_STEPS):
        residual, slope = arm_residual(model, theta, force)
        if residual == 0.0:
            break
        step = residual / slope if slope else math.inf
        target = theta - step
        if not low <= target <= high or not math.isfinite(target):
            target = _bisect(model, low, high, force)
            theta = target
            break
        theta = target
        if abs(step) <= 1e-15 * max(1.0, abs(theta)):
            break
    t = model.terms(theta)
    heave = road_height - (t.patch[1] - model.geometry.design_patch[1])
    state = model.corner.state(theta)
    return StaticEquilibrium(heave, theta, state.wheel_travel, t.strut_length,
                             model.parameters.spring_rate * (model.free_length - t.strut_length),
                             model.static_tyre_force)


def _bisect(model: QuarterCar, low: float, high: float, force: float) -> float:
    """Bracketed root of R over the travel range, or RideError naming the spring."""
    from scipy.optimize import brentq

    r_low, r_high = arm_residual(model, low, force)[0], arm_residual(model, high, force)[0]
    if r_low * r_high > 0.0:
        raise RideError(f'spring.free_length = {model.free_length!r} m: the static '
                        'equilibrium lies outside the travel range (the spring cannot '
                        'hold the car within travel.bump/travel.rebound)')
    return float(brentq(lambda a: arm_residual(model, a, force)[0], low, high,
                        xtol=1e-15, rtol=4.5e-16))

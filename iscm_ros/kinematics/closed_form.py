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
Closed-form position, velocity and acceleration of the ISCM.

From the loop d = A - C = L4 u + s L3 n (paper Eq. 1-5; u, n the slider arm's direction
and normal, s = +1 on the 'positive' branch, -1 on the 'negative'):
L3 = sqrt(|d|^2 - L4^2), u = (L4 d + s L3 J d) / |d|^2, then omega4, dL3/dt (Eq. 15-17),
alpha4 (Eq. 21) and d^2L3/dt^2.  The only divisors are L3 and |d|^2, both > 0 for every
accepted geometry: none of the paper's removable singularities (Eq. 6, 12, 20) survive.
Derivation and errata: docs/kinematics.md, sections "Position" to "Acceleration".

Two paths evaluate the same formulas (:func:`_closed_form`, written once):
:func:`solve_state` for one state with plain :mod:`math` (the node calls it every tick)
and :func:`solve_states` for NumPy arrays (sweeps, analysis).  ROS-free.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple, TypeVar

from iscm_ros.kinematics.geometry import Geometry
import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * math.pi
#: A float or a float64 array: what :func:`_closed_form` computes on.
Real = TypeVar('Real', float, NDArray[np.float64])

#: Names of the state fields, in the order used by CSV files and arrays.
STATE_FIELDS = (
    'crank_angle', 'crank_velocity', 'crank_acceleration',
    'slider_angle', 'slider_angular_velocity', 'slider_angular_acceleration',
    'coupler_length', 'coupler_velocity', 'coupler_acceleration',
)


class MechanismState(NamedTuple):
    """
    Full kinematic state of the ISCM at one instant (SI units).

    Angles are wrapped to (-pi, pi].
    """

    crank_angle: float
    """theta2 [rad]."""
    crank_velocity: float
    """omega2 [rad/s]."""
    crank_acceleration: float
    """alpha2 [rad/s^2]."""
    slider_angle: float
    """theta4, angle of the slider arm C->B [rad]."""
    slider_angular_velocity: float
    """omega4 [rad/s]."""
    slider_angular_acceleration: float
    """alpha4 [rad/s^2]."""
    coupler_length: float
    """L3, distance B->A along the coupler, always > 0 [m]."""
    coupler_velocity: float
    """dL3/dt [m/s]."""
    coupler_acceleration: float
    """d^2 L3/dt^2 [m/s^2]."""


def wrap_angle(angle: float) -> float:
    """Wrap an angle to (-pi, pi]; angles already inside are returned unchanged."""
    if -math.pi < angle <= math.pi:
        return angle
    wrapped = math.pi - (math.pi - angle) % TWO_PI
    # The modulo rounds up to TWO_PI itself when pi - angle is just below 0.
    return math.pi if wrapped == -math.pi else wrapped


def crank_motion(initial_angle: float, velocity: float, acceleration: float,
                 time: float) -> tuple[float, float, float]:
    """
    Crank angle, velocity and acceleration at ``time`` under constant alpha2.

    theta2(t) = theta2(0) + omega2 t + alpha2 t^2 / 2 (unwrapped).
    """
    return (initial_angle + velocity * time + 0.5 * acceleration * time * time,
            velocity + acceleration * time,
            acceleration)


def _closed_form(geometry: Geometry, cos2: Real, sin2: Real, omega2: Real, alpha2: Real,
                 sqrt: Callable[[Real], Real]) -> tuple[Real, ...]:
    """
    Return (ux, uy, L3, omega4, alpha4, dL3/dt, d^2L3/dt^2): the formulas, written once.

    Plain arithmetic on floats (``sqrt`` :func:`math.sqrt`, for :func:`solve_state`) or on
    NumPy arrays (``sqrt`` :func:`numpy.sqrt`, for :func:`solve_states`): the same
    operations in the same order on both paths.
    """
    crank = geometry.crank_length
    offset = geometry.slider_offset
    sign = geometry.branch_sign
    dx = crank * cos2 - geometry.ground_length
    dy = crank * sin2
    r_squared = dx * dx + dy * dy
    coupler = sqrt(r_squared - offset * offset)
    signed_coupler = sign * coupler
    # u = (L4 d + s L3 J d) / R^2, J d = (dy, -dx): one atan2, no singularity.
    ux = (offset * dx + signed_coupler * dy) / r_squared
    uy = (offset * dy - signed_coupler * dx) / r_squared
    sin24 = sin2 * ux - cos2 * uy  # sin(theta2 - theta4)
    cos24 = cos2 * ux + sin2 * uy  # cos(theta2 - theta4)

    tip_speed = crank * omega2
    omega4 = tip_speed * sin24 / signed_coupler
    signed_coupler_velocity = tip_speed * cos24 - offset * omega4

    tangential = crank * alpha2
    centripetal = tip_speed * omega2
    alpha4 = (tangential * sin24 + centripetal * cos24 - offset * omega4 * omega4
              - 2.0 * signed_coupler_velocity * omega4) / signed_coupler
    signed_coupler_acceleration = (tangential * cos24 - centripetal * sin24
                                   - offset * alpha4
                                   + signed_coupler * omega4 * omega4)
    return (ux, uy, coupler, omega4, alpha4, sign * signed_coupler_velocity,
            sign * signed_coupler_acceleration)


def solve_state(geometry: Geometry, crank_angle: float,
                crank_velocity: float = 0.0,
                crank_acceleration: float = 0.0) -> MechanismState:
    """
    Solve the ISCM for one crank state with the closed form.

    Parameters
    ----------
    geometry:
        A validated :class:`~iscm_ros.kinematics.geometry.Geometry`.
    crank_angle:
        theta2 [rad], any real value.
    crank_velocity:
        omega2 [rad/s].
    crank_acceleration:
        alpha2 [rad/s^2].

    Returns
    -------
    MechanismState
        Positions, velocities and accelerations; angles wrapped.

    """
    ux, uy, coupler, omega4, alpha4, coupler_velocity, coupler_acceleration = _closed_form(
        geometry, math.cos(crank_angle), math.sin(crank_angle), crank_velocity,
        crank_acceleration, math.sqrt)
    return MechanismState(
        wrap_angle(crank_angle), crank_velocity, crank_acceleration,
        math.atan2(uy, ux), omega4, alpha4, coupler, coupler_velocity, coupler_acceleration)


#: Samples per NumPy pass of :func:`solve_states`: small enough for the ~20
#: temporaries to stay in cache (about 1.3x faster at 10^6 samples than one pass).
CHUNK_SAMPLES = 16384


def solve_states(geometry: Geometry, crank_angle: ArrayLike,
                 crank_velocity: ArrayLike = 0.0,
                 crank_acceleration: ArrayLike = 0.0
                 ) -> dict[str, NDArray[np.float64]]:
    """
    Vectorised :func:`solve_state` over broadcastable arrays.

    Returns a dict keyed by :data:`STATE_FIELDS` of float64 arrays of the
    broadcast shape.  Agrees with :func:`solve_state` to rounding: the same formulas
    (:func:`_closed_form`); NumPy's sine and cosine may differ from libm's in the last bit.
    """
    inputs = np.broadcast_arrays(np.asarray(crank_angle, dtype=np.float64),
                                 np.asarray(crank_velocity, dtype=np.float64),
                                 np.asarray(crank_acceleration, dtype=np.float64))
    shape = inputs[0].shape
    theta2, omega2, alpha2 = (np.ravel(array) for array in inputs)
    outputs = np.empty((len(STATE_FIELDS), theta2.size))
    for start in range(0, theta2.size, CHUNK_SAMPLES):
        chunk = slice(start, start + CHUNK_SAMPLES)
        _solve_chunk(geometry, theta2[chunk], omega2[chunk], alpha2[chunk], outputs[:, chunk])
    return {field: outputs[index].reshape(shape) for index, field in enumerate(STATE_FIELDS)}


def _solve_chunk(geometry: Geometry, theta2: NDArray[np.float64],
                 omega2: NDArray[np.float64], alpha2: NDArray[np.float64],
                 out: NDArray[np.float64]) -> None:
    """Fill ``out`` (one row per STATE_FIELDS entry) with the states of 1-D inputs."""
    ux, uy, out[6], out[4], out[5], out[7], out[8] = _closed_form(
        geometry, np.cos(theta2), np.sin(theta2), omega2, alpha2, np.sqrt)
    wrapped = np.pi - np.mod(np.pi - theta2, TWO_PI)
    inside = (theta2 > -np.pi) & (theta2 <= np.pi)
    out[0] = np.where(inside, theta2, np.where(wrapped == -np.pi, np.pi, wrapped))
    out[1] = omega2
    out[2] = alpha2
    out[3] = np.arctan2(uy, ux)


def loop_closure_residual(geometry: Geometry, state: MechanismState) -> float:
    """
    Distance between A via the crank and A via slider arm + coupler [m].

    ``|L2 e(th2) - (C + L4 u(th4) + s L3 n(th4))|``: zero for a valid state.
    """
    cos4 = math.cos(state.slider_angle)
    sin4 = math.sin(state.slider_angle)
    signed_coupler = geometry.branch_sign * state.coupler_length
    ax = geometry.ground_length + geometry.slider_offset * cos4 - signed_coupler * sin4
    ay = geometry.slider_offset * sin4 + signed_coupler * cos4
    return math.hypot(geometry.crank_length * math.cos(state.crank_angle) - ax,
                      geometry.crank_length * math.sin(state.crank_angle) - ay)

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
Inverse of the ISCM: the crank angle from a measured coupler length (damper potentiometer).

The coupler is the tangent from A to the circle of radius L4 about C, so
|AC|^2 = L3^2 + L4^2 = L1^2 + L2^2 - 2 L1 L2 cos theta2 on both assembly branches.
With the half-angle forms of that law of cosines,

  L3^2 - L3min^2 = 4 L1 L2 sin^2(theta2 / 2),   L3max^2 - L3^2 = 4 L1 L2 cos^2(theta2 / 2),

  theta2 = +-2 atan2(sqrt(L3^2 + L4^2 - (L1 - L2)^2), sqrt((L1 + L2)^2 - L3^2 - L4^2)),

which keeps full precision at both ends, where an acos would lose half the digits.
The two roots +-theta2 meet at L3min (theta2 = 0) and L3max (theta2 = pi).
``crank_side`` picks one: ``'upper'`` theta2 in [0, pi], ``'lower'`` theta2 in [-pi, 0].
A length cannot tell a crank that passes through theta2 = 0 or pi from one that turns back
there, so the side never changes: the angle reflects at the extremes.  Continuity with
the last accepted sample (``previous_angle``) adds the multiple of 2 pi nearest it, so a
crank on the lower side at L3max is -pi + 2 pi k, never a jump of 2 pi.

Rate: dL3/dt = (L1 L2 sin theta2 / L3) omega2.  At sin theta2 = 0 the length is stationary
and says nothing about omega2; where |sin theta2| <= :data:`UNOBSERVABLE_SINE` the crank
velocity is reported as 0.0 with ``observable`` False, for the caller to estimate it
instead (never NaN or inf).  docs/drives.md, "Inverse".  Scalar :mod:`math` path and
NumPy path; ROS-free.
"""

from __future__ import annotations

import math
from typing import Optional

from iscm_ros.kinematics.closed_form import TWO_PI
from iscm_ros.kinematics.geometry import Geometry
import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Values of ``crank_side``: theta2 in [0, pi] ('upper') or in [-pi, 0] ('lower').
CRANK_SIDES = ('upper', 'lower')
#: |sin theta2| at or below which dL3/dt does not determine omega2: about the resolution
#: of theta2 itself near the extremes, where a rounding of L3 moves it by ~sqrt(eps).
UNOBSERVABLE_SINE = math.sqrt(np.finfo(float).eps)


class CouplerLengthError(ValueError):
    """A coupler length the mechanism cannot reach, or an unknown crank side."""


def _side_sign(crank_side: str) -> float:
    if crank_side not in CRANK_SIDES:
        raise CouplerLengthError(f'crank_side = {crank_side!r}: must be one of '
                                 f'{", ".join(repr(side) for side in CRANK_SIDES)}')
    return 1.0 if crank_side == 'upper' else -1.0


def _range_error(geometry: Geometry, coupler_length: object) -> CouplerLengthError:
    return CouplerLengthError(
        f'coupler_length = {coupler_length!r} m: outside [{geometry.min_coupler_length!r}, '
        f'{geometry.max_coupler_length!r}] m, the lengths this mechanism reaches')


def crank_angle_from_coupler_length(geometry: Geometry, coupler_length: float,
                                    crank_side: str = 'upper',
                                    previous_angle: Optional[float] = None) -> float:
    """
    Return theta2 [rad] at which the coupler is ``coupler_length`` (L3) long.

    On ``crank_side`` (see :data:`CRANK_SIDES`); with ``previous_angle`` (the last
    accepted theta2, unwrapped) shifted by the multiple of 2 pi nearest it, otherwise
    within [-pi, pi].  Raises :class:`CouplerLengthError` outside
    [min_coupler_length, max_coupler_length] (NaN included).
    """
    sign = _side_sign(crank_side)
    if not geometry.min_coupler_length <= coupler_length <= geometry.max_coupler_length:
        raise _range_error(geometry, coupler_length)
    ground, crank = geometry.ground_length, geometry.crank_length
    squared = coupler_length * coupler_length + geometry.slider_offset ** 2
    # Rounding may leave -ulp at an end of the accepted range: clamp to the meeting root.
    below = max(squared - (ground - crank) ** 2, 0.0)
    above = max((ground + crank) ** 2 - squared, 0.0)
    angle = sign * 2.0 * math.atan2(math.sqrt(below), math.sqrt(above))
    if previous_angle is None:
        return angle
    return angle + TWO_PI * round((previous_angle - angle) / TWO_PI)


def crank_angles_from_coupler_lengths(geometry: Geometry, coupler_length: ArrayLike,
                                      crank_side: str = 'upper') -> NDArray[np.float64]:
    """
    Vectorised :func:`crank_angle_from_coupler_length` (no ``previous_angle``).

    Raises :class:`CouplerLengthError` naming the first length out of range.
    """
    sign = _side_sign(crank_side)
    lengths = np.asarray(coupler_length, dtype=np.float64)
    inside = (lengths >= geometry.min_coupler_length) & (lengths <= geometry.max_coupler_length)
    if not np.all(inside):
        raise _range_error(geometry, float(lengths[~inside].flat[0]))
    ground, crank = geometry.ground_length, geometry.crank_length
    squared = lengths * lengths + geometry.slider_offset ** 2
    below = np.maximum(squared - (ground - crank) ** 2, 0.0)
    above = np.maximum((ground + crank) ** 2 - squared, 0.0)
    return sign * 2.0 * np.arctan2(np.sqrt(below), np.sqrt(above))


def _coupler_length_at(geometry: Geometry, sine: float, cosine: float) -> float:
    dx = geometry.crank_length * cosine - geometry.ground_length
    dy = geometry.crank_length * sine
    return math.sqrt(dx * dx + dy * dy - geometry.slider_offset ** 2)


def crank_velocity_from_coupler_velocity(geometry: Geometry, crank_angle: float,
                                         coupler_velocity: float) -> tuple[float, bool]:
    """
    Return (omega2 [rad/s], observable) from dL3/dt [m/s] at theta2 = ``crank_angle``.

    omega2 = L3 dL3/dt / (L1 L2 sin theta2); (0.0, False) where
    |sin theta2| <= :data:`UNOBSERVABLE_SINE` (L3 at its minimum or maximum).
    """
    sine = math.sin(crank_angle)
    if abs(sine) <= UNOBSERVABLE_SINE:
        return 0.0, False
    coupler = _coupler_length_at(geometry, sine, math.cos(crank_angle))
    gain = geometry.ground_length * geometry.crank_length * sine
    return coupler * coupler_velocity / gain, True


def crank_velocities_from_coupler_velocities(
        geometry: Geometry, crank_angle: ArrayLike, coupler_velocity: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Vectorised :func:`crank_velocity_from_coupler_velocity`: (omega2, observable)."""
    theta2, velocity = np.broadcast_arrays(np.asarray(crank_angle, dtype=np.float64),
                                           np.asarray(coupler_velocity, dtype=np.float64))
    sine = np.sin(theta2)
    dx = geometry.crank_length * np.cos(theta2) - geometry.ground_length
    dy = geometry.crank_length * sine
    coupler = np.sqrt(dx * dx + dy * dy - geometry.slider_offset ** 2)
    observable = np.abs(sine) > UNOBSERVABLE_SINE
    gain = geometry.ground_length * geometry.crank_length * np.where(observable, sine, 1.0)
    return np.where(observable, coupler * velocity / gain, 0.0), observable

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
The corner's positions and their first and second derivatives in the arm angle, exact.

Corner frame (outboard distance y, height z), relative to the body; the body heave h
adds to every z.  With the lower arm at angle theta from design (psi = psi0 + theta),
u = A - O = L2 (cos psi, sin psi), u' = J u, u'' = -u (J: +90 degrees), d = A - C, and
the corner's closed form (:mod:`iscm_ros.suspension.corner`; paper Eq. 8, 12):

* strut: L3 = sqrt(|d|^2 - L4^2), L3' = d.u' / L3,
  L3'' = (L2^2 - d.u - L3'^2) / L3, strut length L = L3 + (design L - design L3);
* knuckle angle beta = angle(d) + atan(s L4 / L3) (the direction e3 of the strut axis),
  omega = beta' = (d x u' - s L4 L3') / |d|^2 (the paper's Eq. 16 per unit arm rate),
  omega' by the quotient rule (``_omega_rate``);
* a knuckle point X = A + x1 e3 + x2 J e3:  X' = u' + omega J (X - A),
  X'' = -u + omega' J (X - A) - omega^2 (X - A);
* the arm's centre G = O + u / 2:  G' = u' / 2, G'' = -u / 2.

:func:`corner_terms` evaluates them with ``math`` (scalars, the integrator's path) or
``numpy`` (arrays, the outputs); tests compare every value with
:class:`~iscm_ros.suspension.MacPhersonCorner` and every derivative with finite
differences.  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from iscm_ros.suspension.corner import MacPhersonCorner


class CornerTerms(NamedTuple):
    """Corner-frame kinematics at one arm angle (or arrays of them), relative to the body."""

    strut_length: Any
    strut_rate: Any
    """dL/dtheta [m/rad] (< 0: the strut shortens in bump)."""
    strut_curvature: Any
    """d2L/dtheta2 [m/rad^2]."""
    omega: Any
    """d beta / d theta: knuckle rotation per unit arm rotation [-]."""
    omega_rate: Any
    """d omega / d theta [1/rad]."""
    wheel: tuple[Any, Any]
    wheel_rate: tuple[Any, Any]
    wheel_curvature: tuple[Any, Any]
    patch: tuple[Any, Any]
    patch_rate: tuple[Any, Any]
    patch_curvature: tuple[Any, Any]
    arm_center: tuple[Any, Any]
    arm_center_rate: tuple[Any, Any]
    arm_center_curvature: tuple[Any, Any]


class CornerGeometry:
    """
    The constants of a corner's closed form, read from a :class:`MacPhersonCorner`.

    Attributes mirror the corner: ``pivot`` O and ``top`` C (corner frame), the arm
    length L2, the signed offset s L4, the design arm direction psi0, the knuckle-local
    coordinates of wheel_center and contact_patch, and the strut length minus L3.
    """

    def __init__(self, corner: MacPhersonCorner) -> None:
        o, c, w, p = (corner.hardpoints.outboard(name) for name in (
            'lower_arm_inboard', 'strut_top', 'wheel_center', 'contact_patch'))
        self.corner = corner
        self.pivot, self.top = o, c
        self.arm_length = corner.crank_length
        self.signed_offset = corner.branch_sign * corner.slider_offset
        self.design_arm_direction = corner.arm_direction
        self.wheel_local, self.patch_local = corner.wheel_local, corner.patch_local
        self.strut_extra = corner.strut_extra
        self.design_wheel, self.design_patch = w, p


def _knuckle_point(local: tuple[float, float], a: tuple[Any, Any], e: tuple[Any, Any],
                   du: tuple[Any, Any], u: tuple[Any, Any], omega: Any,
                   omega_rate: Any) -> tuple[tuple[Any, Any], ...]:
    """Position, first and second derivative of the knuckle point at ``local``."""
    ry = local[0] * e[0] - local[1] * e[1]  # X - A = x1 e3 + x2 J e3
    rz = local[0] * e[1] + local[1] * e[0]
    return ((a[0] + ry, a[1] + rz),
            (du[0] - omega * rz, du[1] + omega * ry),
            (-u[0] - omega_rate * rz - omega * omega * ry,
             -u[1] + omega_rate * ry - omega * omega * rz))


def corner_terms(geometry: CornerGeometry, theta: Any, xp: Any = math) -> CornerTerms:
    """
    Evaluate the corner kinematics at arm angle ``theta`` [rad] (relative to the body).

    ``xp`` is :mod:`math` for a float or :mod:`numpy` for an array.  No range check:
    the caller keeps ``theta`` inside :attr:`MacPhersonCorner.lower_arm_angle_range`.
    """
    (o_y, o_z), (c_y, c_z) = geometry.pivot, geometry.top
    arm, offset = geometry.arm_length, geometry.signed_offset
    psi = geometry.design_arm_direction + theta
    u = (arm * xp.cos(psi), arm * xp.sin(psi))
    du = (-u[1], u[0])
    a = (o_y + u[0], o_z + u[1])
    d = (a[0] - c_y, a[1] - c_z)
    r2 = d[0] * d[0] + d[1] * d[1]
    coupler = xp.sqrt(r2 - offset * offset)
    e = ((coupler * d[0] - offset * d[1]) / r2, (coupler * d[1] + offset * d[0]) / r2)
    d_du = d[0] * du[0] + d[1] * du[1]
    coupler_rate = d_du / coupler
    coupler_curvature = (arm * arm - (d[0] * u[0] + d[1] * u[1])
                         - coupler_rate * coupler_rate) / coupler
    cross = d[0] * du[1] - d[1] * du[0]  # d x u'
    omega = (cross - offset * coupler_rate) / r2
    # (d x u')' = -(d x u), (|d|^2)' = 2 d.u'
    omega_rate = (-(d[0] * u[1] - d[1] * u[0]) - offset * coupler_curvature
                  - 2.0 * d_du * omega) / r2
    wheel = _knuckle_point(geometry.wheel_local, a, e, du, u, omega, omega_rate)
    patch = _knuckle_point(geometry.patch_local, a, e, du, u, omega, omega_rate)
    return CornerTerms(
        coupler + geometry.strut_extra, coupler_rate, coupler_curvature, omega, omega_rate,
        *wheel, *patch, (o_y + 0.5 * u[0], o_z + 0.5 * u[1]), (0.5 * du[0], 0.5 * du[1]),
        (-0.5 * u[0], -0.5 * u[1]))

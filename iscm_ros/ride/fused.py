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
The integrator's right-hand side in one function.

The same arithmetic as
:meth:`QuarterCar.accelerations <iscm_ros.ride.dynamics.QuarterCar.accelerations>`:
:func:`right_hand_side` returns ``f(t, y) -> [h', theta', h'', theta'']`` with every
constant bound to a local name and the corner terms, inertia terms and forces inlined
(no NamedTuple per call): the solver calls it some 26 000 times for 10 s of ISO road,
and the split version costs 1.7x as much per call (9 us against 5 us, measured).
Only the terms the equations use are formed (the z components of the patch, the wheel
and arm centre in full).  The tests compare it with
:meth:`~iscm_ros.ride.dynamics.QuarterCar.accelerations` to rounding.  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from iscm_ros.ride.dynamics import QuarterCar


def right_hand_side(model: QuarterCar, height: Callable[[float], float],
                    rate: Callable[[float], float], force: float, contact: bool,
                    with_rate: bool = True) -> Callable[[float, Any], list[float]]:
    """
    Return f(t, (h, theta, h', theta')) of the quarter car on a road ``height(t)``.

    ``contact`` False: no tyre force (off the road); ``with_rate`` False: r' is not
    evaluated (no tyre damping).  ``force``: the external strut force [N], held.
    """
    g = model.geometry
    (o_y, o_z), (c_y, c_z) = g.pivot, g.top
    arm, offset, psi0, extra = g.arm_length, g.signed_offset, g.design_arm_direction, \
        g.strut_extra
    (w1, w2), (p1, p2) = g.wheel_local, g.patch_local
    (total, m_a, i_a, m_u, i_u, grav, k, free, bump, rebound, k_t, c_t, static,
     patch0) = model._k
    arm2 = arm * arm
    off2 = offset * offset
    weight = grav * total
    tyre_on = 1.0 if contact else 0.0
    cos, sin, sqrt = math.cos, math.sin, math.sqrt

    def f(t: float, y: Any) -> list[float]:
        h, theta, hv, tv = y
        psi = psi0 + theta
        uy, uz = arm * cos(psi), arm * sin(psi)
        ay, az = o_y + uy, o_z + uz
        dy, dz = ay - c_y, az - c_z
        r2 = dy * dy + dz * dz
        coupler = sqrt(r2 - off2)
        ey, ez = (coupler * dy - offset * dz) / r2, (coupler * dz + offset * dy) / r2
        d_du = uy * dz - uz * dy  # d . u', u' = (-uz, uy)
        l_rate = d_du / coupler
        l_curv = (arm2 - (dy * uy + dz * uz) - l_rate * l_rate) / coupler
        omega = (dy * uy + dz * uz - offset * l_rate) / r2  # d x u' = d . u
        omega_rate = (-(dy * uz - dz * uy) - offset * l_curv - 2.0 * d_du * omega) / r2
        oo = omega * omega
        # wheel centre W = A + w1 e + w2 J e: rate and curvature (y, z)
        ry, rz = w1 * ey - w2 * ez, w1 * ez + w2 * ey
        wy, wz = -uz - omega * rz, uy + omega * ry
        wyy, wzz = -uy - omega_rate * rz - oo * ry, -uz + omega_rate * ry - oo * rz
        # contact patch: z, z', z''
        qy, qz = p1 * ey - p2 * ez, p1 * ez + p2 * ey
        pz = az + qz
        pz1 = uy + omega * qy
        # arm centre G = O + u / 2
        gy, gz = -0.5 * uz, 0.5 * uy
        m12 = m_a * gz + m_u * wz
        m22 = (m_a * (gy * gy + gz * gz) + i_a + m_u * (wy * wy + wz * wz) + i_u * oo)
        rate2 = tv * tv
        c1 = (m_a * (-0.5 * uz) + m_u * wzz) * rate2
        c2 = (m_a * (gy * (-0.5 * uy) + gz * (-0.5 * uz)) + m_u * (wy * wyy + wz * wzz)
              + i_u * omega * omega_rate) * rate2
        strut_velocity = l_rate * tv
        strut = k * (free - coupler - extra) - (bump if strut_velocity < 0.0 else rebound) \
            * strut_velocity + force
        tyre = static + k_t * (height(t) - (h + pz - patch0))
        if c_t and with_rate:
            tyre += c_t * (rate(t) - (hv + pz1 * tv))
        tyre *= tyre_on
        q1 = -weight + tyre - c1
        q2 = -grav * m12 + strut * l_rate + tyre * pz1 - c2
        det = total * m22 - m12 * m12
        return [hv, tv, (m22 * q1 - m12 * q2) / det, (total * q2 - m12 * q1) / det]

    return f


def tyre_function(model: QuarterCar, height: Callable[[float], float],
                  rate: Callable[[float], float]) -> Callable[[float, Any], float]:
    """
    Return g(t, y): the unclipped tyre force [N] of the state, the lift-off/landing event.

    F_t0 + k_t (r - dz_P) + c_t (r' - z_P'), as :meth:`QuarterCar.forces` computes it.
    """
    g = model.geometry
    (o_y, o_z), (c_y, c_z) = g.pivot, g.top
    arm, offset, psi0 = g.arm_length, g.signed_offset, g.design_arm_direction
    p1, p2 = g.patch_local
    k_t, c_t, static, patch0 = model._k[10:14]
    off2 = offset * offset
    cos, sin, sqrt = math.cos, math.sin, math.sqrt

    def tyre(t: float, y: Any) -> float:
        h, theta, hv, tv = y
        psi = psi0 + theta
        uy, uz = arm * cos(psi), arm * sin(psi)
        dy, dz = o_y + uy - c_y, o_z + uz - c_z
        r2 = dy * dy + dz * dz
        coupler = sqrt(r2 - off2)
        ey, ez = (coupler * dy - offset * dz) / r2, (coupler * dz + offset * dy) / r2
        load = static + k_t * (height(t) - (h + o_z + uz + p1 * ez + p2 * ey - patch0))
        if c_t:
            omega = (dy * uy + dz * uz - offset * (uy * dz - uz * dy) / coupler) / r2
            load += c_t * (rate(t) - (hv + (uy + omega * (p1 * ey - p2 * ez)) * tv))
        return float(load)

    return tyre

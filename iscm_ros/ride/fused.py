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
The quarter car's right-hand side fused into one scalar function: the plant's and the solver's.

:meth:`QuarterCar.accelerations <iscm_ros.ride.dynamics.QuarterCar.accelerations>`
evaluates :func:`~iscm_ros.ride.kinematics.corner_terms` (every point, rate and
curvature, as a NamedTuple) and then the forces.  :func:`fused_evaluate` computes the
same (h'', theta'') with every constant bound to a local name, the corner terms, inertia
terms and forces inlined (no NamedTuple per call), and only the terms the equations of
motion use -- the arm centre's |G'|^2 = L2^2 / 4 and G'.G'' = 0 are constants, the contact
patch's curvature is not needed: the same expressions in the same order, so it agrees
with the library to rounding (test/ride/test_ride_plant.py and test_ride_model.py hold it
to 1e-12).  Its users: :class:`FusedRhs` (the real-time plant's RK4, four calls a step)
and :func:`right_hand_side` (the integrator's f(t, y): the solver calls it some 26 000
times for 10 s of ISO road, and the split version costs 1.7x as much per call, 9 us
against 5 us, measured).  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional

from iscm_ros.ride.dynamics import QuarterCar

#: evaluate(theta, h, h', theta', r, r', force, contact) -> (h'', theta'', tyre force,
#: unclipped tyre force, strut force) [SI]; ``contact`` as ``QuarterCar.accelerations``.
Evaluate = Callable[[float, float, float, float, float, float, float, Optional[bool]],
                    tuple[float, float, float, float, float]]


def fused_evaluate(model: QuarterCar) -> Evaluate:
    """
    Return the fused :data:`Evaluate` of ``model``.

    ``contact`` True: the unclipped tyre force acts; False: none (off the road); None:
    the tyre force clipped at 0.  r' is not read when the tyre has no damping.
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
    half_m_a, quarter_m_a = 0.5 * m_a, 0.25 * m_a  # exact: powers of two
    cos, sin, sqrt = math.cos, math.sin, math.sqrt

    def evaluate(theta: float, h: float, hv: float, tv: float, r: float, rr: float,
                 force: float, contact: Optional[bool] = True
                 ) -> tuple[float, float, float, float, float]:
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
        # contact patch: z, z'
        qy, qz = p1 * ey - p2 * ez, p1 * ez + p2 * ey
        pz = az + qz
        pz1 = uy + omega * qy
        # arm centre G = O + u / 2: G' = u' / 2 = (-uz, uy) / 2, G'' = -u / 2, so
        # m_a G'z = m_a uy / 2, m_a |G'|^2 = m_a |u|^2 / 4, m_a G''z = -m_a uz / 2 and
        # G'.G'' = 0 (the two products cancel to the bit: the halves scale exactly)
        m12 = half_m_a * uy + m_u * wz
        m22 = (quarter_m_a * (uz * uz + uy * uy) + i_a + m_u * (wy * wy + wz * wz)
               + i_u * oo)
        rate2 = tv * tv
        c1 = (-half_m_a * uz + m_u * wzz) * rate2
        c2 = (m_u * (wy * wyy + wz * wzz) + i_u * omega * omega_rate) * rate2
        strut_velocity = l_rate * tv
        strut = k * (free - (coupler + extra)) \
            - (bump if strut_velocity < 0.0 else rebound) * strut_velocity + force
        unclipped = static + k_t * (r - (h + pz - patch0))
        if c_t:
            unclipped += c_t * (rr - (hv + pz1 * tv))
        if contact is None:
            tyre = max(unclipped, 0.0)
        else:
            tyre = unclipped if contact else 0.0
        q1 = -weight + tyre - c1
        q2 = -grav * m12 + strut * l_rate + tyre * pz1 - c2
        det = total * m22 - m12 * m12
        return ((m22 * q1 - m12 * q2) / det, (total * q2 - m12 * q1) / det, tyre, unclipped,
                strut)

    return evaluate


class FusedRhs:
    """(h'', theta'') and the outputs of one :class:`QuarterCar`, scalar and fused."""

    def __init__(self, model: QuarterCar) -> None:
        g = model.geometry
        self.model = model
        #: The fused :data:`Evaluate`: (h'', theta'', tyre, unclipped tyre, strut force).
        self.evaluate = fused_evaluate(model)
        (self._oy, self._oz), (self._cy, self._cz) = g.pivot, g.top
        self._arm, self._off, self._psi0 = g.arm_length, g.signed_offset, \
            g.design_arm_direction

    def strut_rate(self, theta: float) -> float:
        """Return dL/dtheta [m/rad] at ``theta``."""
        arm, psi = self._arm, self._psi0 + theta
        u0, u1 = arm * math.cos(psi), arm * math.sin(psi)
        d0, d1 = self._oy + u0 - self._cy, self._oz + u1 - self._cz
        coupler = math.sqrt(d0 * d0 + d1 * d1 - self._off * self._off)
        return (d1 * u0 - d0 * u1) / coupler

    def __call__(self, theta: float, h: float, hv: float, av: float, r: float, rr: float,
                 force: float, contact: Optional[bool] = True) -> tuple[float, float]:
        """Return (h'', theta''), as ``QuarterCar.accelerations`` (same ``contact`` rule)."""
        return self.evaluate(theta, h, hv, av, r, rr, force, contact)[:2]


def right_hand_side(model: QuarterCar, height: Callable[[float], float],
                    rate: Callable[[float], float], force: float,
                    contact: bool) -> Callable[[float, Any], list[float]]:
    """
    Return f(t, (h, theta, h', theta')) of the quarter car on a road ``height(t)``.

    ``contact`` False: no tyre force (off the road); ``rate`` is not called when the tyre
    has no damping.  ``force``: the external strut force [N], held.
    """
    evaluate = fused_evaluate(model)
    damped = bool(model.parameters.tyre_damping)

    def f(t: float, y: Any) -> list[float]:
        h, theta, hv, tv = y
        hdd, tdd, _, _, _ = evaluate(theta, h, hv, tv, height(t), rate(t) if damped else 0.0,
                                     force, contact)
        return [hv, tv, hdd, tdd]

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

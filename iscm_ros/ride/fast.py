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
The quarter car's right-hand side fused into one scalar function, for the real-time plant.

:meth:`QuarterCar.accelerations <iscm_ros.ride.dynamics.QuarterCar.accelerations>`
evaluates :func:`~iscm_ros.ride.kinematics.corner_terms` (every point, rate and
curvature, as a NamedTuple) and then the forces; a plant step at 1 kHz calls it four
times.  :class:`FusedRhs` computes the same (h'', theta'') with only the terms the
equations of motion use -- the arm centre's |G'|^2 = L2^2 / 4 and G'.G'' = 0 are
constants, the contact patch's curvature is not needed -- and the model's constants
unpacked once: the same expressions in the same order, so it agrees with the library to
rounding (test/ride/test_ride_plant.py holds it to 1e-12).  ROS-free.
"""

from __future__ import annotations

import math
from typing import Optional

from iscm_ros.ride.dynamics import QuarterCar


class FusedRhs:
    """(h'', theta'') and the outputs of one :class:`QuarterCar`, scalar and fused."""

    def __init__(self, model: QuarterCar) -> None:
        g = model.geometry
        p = model.parameters
        self.model = model
        (self._oy, self._oz), (self._cy, self._cz) = g.pivot, g.top
        self._arm, self._off, self._psi0 = g.arm_length, g.signed_offset, \
            g.design_arm_direction
        self._wx, self._wz = g.wheel_local
        self._px, self._pz = g.patch_local
        self._extra, self._patch0 = g.strut_extra, g.design_patch[1]
        self._total = p.sprung_mass + p.lower_arm_mass + p.unsprung_mass
        self._ma, self._ia, self._mu, self._iu = (p.lower_arm_mass, p.lower_arm_inertia,
                                                  p.unsprung_mass, p.unsprung_inertia)
        self._g, self._k, self._free = p.gravity, p.spring_rate, model.free_length
        self._bump, self._rebound = p.damper_bump, p.damper_rebound
        self._kt, self._ct, self._ft0 = p.tyre_rate, p.tyre_damping, model.static_tyre_force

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

    def evaluate(self, theta: float, h: float, hv: float, av: float, r: float, rr: float,
                 force: float, contact: Optional[bool] = True
                 ) -> tuple[float, float, float, float, float]:
        """Return (h'', theta'', tyre force, unclipped tyre force, strut force) [SI]."""
        arm, off = self._arm, self._off
        psi = self._psi0 + theta
        u0, u1 = arm * math.cos(psi), arm * math.sin(psi)
        du0, du1 = -u1, u0
        a0, a1 = self._oy + u0, self._oz + u1
        d0, d1 = a0 - self._cy, a1 - self._cz
        r2 = d0 * d0 + d1 * d1
        coupler = math.sqrt(r2 - off * off)
        e0, e1 = (coupler * d0 - off * d1) / r2, (coupler * d1 + off * d0) / r2
        d_du = d0 * du0 + d1 * du1
        rate = d_du / coupler
        curvature = (arm * arm - (d0 * u0 + d1 * u1) - rate * rate) / coupler
        omega = ((d0 * du1 - d1 * du0) - off * rate) / r2
        omega_rate = (-(d0 * u1 - d1 * u0) - off * curvature - 2.0 * d_du * omega) / r2
        # Wheel centre: rate and curvature; contact patch: height and rate.
        x1, x2 = self._wx, self._wz
        ry, rz = x1 * e0 - x2 * e1, x1 * e1 + x2 * e0
        wy, wz = du0 - omega * rz, du1 + omega * ry
        wyy = -u0 - omega_rate * rz - omega * omega * ry
        wzz = -u1 + omega_rate * ry - omega * omega * rz
        x1, x2 = self._px, self._pz
        pry, prz = x1 * e0 - x2 * e1, x1 * e1 + x2 * e0
        patch, patch_rate = a1 + prz, du1 + omega * pry
        # Arm centre G = O + u / 2: G' = u' / 2, G'' = -u / 2.
        gy, gz, gyy, gzz = 0.5 * du0, 0.5 * du1, -0.5 * u0, -0.5 * u1
        ma, mu, iu = self._ma, self._mu, self._iu
        m12 = ma * gz + mu * wz
        m22 = (ma * (gy * gy + gz * gz) + self._ia + mu * (wy * wy + wz * wz)
               + iu * omega * omega)
        v1 = ma * gzz + mu * wzz
        v2 = ma * (gy * gyy + gz * gzz) + mu * (wy * wyy + wz * wzz) + iu * omega * omega_rate
        strut_velocity = rate * av
        spring = self._k * (self._free - (coupler + self._extra))
        damper = -(self._bump if strut_velocity < 0.0 else self._rebound) * strut_velocity
        unclipped = self._ft0 + self._kt * (r - (h + patch - self._patch0)) \
            + self._ct * (rr - (hv + patch_rate * av))
        if contact is None:
            tyre = max(unclipped, 0.0)
        else:
            tyre = unclipped if contact else 0.0
        strut = spring + damper + force
        rate2 = av * av
        total, gravity = self._total, self._g
        q1 = -gravity * total + tyre - v1 * rate2
        q2 = -gravity * m12 + strut * rate + tyre * patch_rate - v2 * rate2
        det = total * m22 - m12 * m12
        return ((m22 * q1 - m12 * q2) / det, (total * q2 - m12 * q1) / det, tyre, unclipped,
                strut)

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
Equations of motion of the MacPherson quarter car, from the exact corner kinematics.

Generalised coordinates q = (h, theta): body heave [m] and lower-arm angle relative to
the body [rad] (the corner's ``lower_arm_angle``).  Each point's vertical position is
its corner-frame z plus h; :mod:`.kinematics` gives the first and second derivatives in
theta.  Kinetic energy of body (m_b), arm (m_a, I_a about its centre G, rotating at
theta') and knuckle (m_u at wheel_center W, I_u, rotating at omega theta'):

    M11 = m_b + m_a + m_u,  M12 = m_a G_z' + m_u W_z',
    M22 = m_a |G'|^2 + I_a + m_u |W'|^2 + I_u omega^2,

velocity-product terms (Lagrange; M depends on theta only)

    c1 = (m_a G_z'' + m_u W_z'') theta'^2,
    c2 = (m_a G'.G'' + m_u W'.W'' + I_u omega omega') theta'^2,

and generalised forces by virtual work: gravity -g (m_tot, m_a G_z' + m_u W_z'), the
strut force F (positive extending) F (0, L'), the vertical tyre force F_t at the contact
patch F_t (1, P_z').  Then M q'' = Q - c.  The strut force is the spring
k (L_free - L), the damper -c(L') L' (bump coefficient while L' < 0, rebound otherwise)
and an external actuator force.  The tyre force is
F_t0 + k_t (r - (z_P - z_P0)) + c_t (r' - z_P') with F_t0 the total weight, clipped at 0
when the tyre is off the road (the ``contact`` flag; :mod:`.simulate` switches it at
the located crossing).  ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional

from iscm_ros.ride.kinematics import corner_terms, CornerGeometry, CornerTerms
from iscm_ros.ride.params import QuarterCarParameters
from iscm_ros.suspension.corner import MacPhersonCorner


class Forces(NamedTuple):
    """The forces at one state [N]; strut force positive extending, tyre force up."""

    spring: Any
    damper: Any
    strut: Any
    """spring + damper + external."""
    tyre: Any
    tyre_unclipped: Any
    """F_t0 + k_t (r - dz_P) + c_t (r' - z_P'): the tyre force if it could pull."""


class QuarterCar:
    """
    A MacPherson quarter car: a validated corner and its ride parameters.

    Attributes
    ----------
    corner, parameters, geometry:
        The corner, the :class:`QuarterCarParameters`, its closed-form constants.
    free_length:
        Spring free length [m] (the design equilibrium's when the parameter is omitted).
    static_tyre_force:
        F_t0 = total weight [N].

    """

    def __init__(self, corner: MacPhersonCorner, parameters: QuarterCarParameters) -> None:
        self.corner = corner
        self.parameters = parameters
        self.geometry = CornerGeometry(corner)
        self.static_tyre_force = parameters.total_weight
        self.design = corner_terms(self.geometry, 0.0)
        if parameters.spring_free_length is None:
            self.free_length = self.design.strut_length + self.design_spring_force() \
                / parameters.spring_rate
        else:
            self.free_length = parameters.spring_free_length
        p = parameters
        self._k = (p.sprung_mass + p.lower_arm_mass + p.unsprung_mass, p.lower_arm_mass,
                   p.lower_arm_inertia, p.unsprung_mass, p.unsprung_inertia, p.gravity,
                   p.spring_rate, self.free_length, p.damper_bump, p.damper_rebound,
                   p.tyre_rate, p.tyre_damping, self.static_tyre_force,
                   self.geometry.design_patch[1])

    def terms(self, theta: Any, xp: Any = math) -> CornerTerms:
        """Corner kinematics at arm angle(s) ``theta`` (see :func:`.corner_terms`)."""
        return corner_terms(self.geometry, theta, xp)

    def design_spring_force(self) -> float:
        """Spring force [N] that holds the design still on a flat road (F_t = F_t0)."""
        return self.static_strut_force(self.design)

    def static_strut_force(self, terms: CornerTerms) -> float:
        """Strut force [N] in equilibrium with gravity and F_t = F_t0 at ``terms``."""
        p = self.parameters
        gravity_moment = p.gravity * (p.lower_arm_mass * terms.arm_center_rate[1]
                                      + p.unsprung_mass * terms.wheel_rate[1])
        return (gravity_moment - self.static_tyre_force * terms.patch_rate[1]) \
            / terms.strut_rate

    def forces(self, terms: CornerTerms, heave: Any, heave_rate: Any, arm_rate: Any,
               road_height: Any, road_rate: Any, force: Any = 0.0, xp: Any = math,
               contact: Optional[Any] = None) -> Forces:
        """
        Return the forces at a state (scalars with ``math``, arrays with ``numpy``).

        ``contact`` None: the tyre force is clipped at 0 (max); True/False: the branch.
        """
        (_, _, _, _, _, _, rate, free, bump, rebound, tyre_rate, tyre_damping, static,
         patch0) = self._k
        strut_velocity = terms.strut_rate * arm_rate
        spring = rate * (free - terms.strut_length)
        if xp is math:
            damper = -(bump if strut_velocity < 0.0 else rebound) * strut_velocity
        else:
            damper = -xp.where(strut_velocity < 0.0, bump, rebound) * strut_velocity
        patch_height = heave + terms.patch[1] - patch0
        patch_rate = heave_rate + terms.patch_rate[1] * arm_rate
        unclipped = static + tyre_rate * (road_height - patch_height) \
            + tyre_damping * (road_rate - patch_rate)
        if contact is None:
            tyre = max(unclipped, 0.0) if xp is math else xp.maximum(unclipped, 0.0)
        else:
            tyre = unclipped if contact else 0.0 * unclipped
        return Forces(spring, damper, spring + damper + force, tyre, unclipped)

    def accelerations(self, theta: Any, heave: Any, heave_rate: Any, arm_rate: Any,
                      road_height: Any, road_rate: Any, force: Any = 0.0,
                      contact: Optional[bool] = True, xp: Any = math) -> tuple[Any, Any]:
        """
        Return (h'', theta'') from M q'' = Q - c: the integrator's right-hand side.

        Scalars with ``xp`` = :mod:`math`, arrays with :mod:`numpy`.  ``contact``
        True: the tyre force unclipped (the integrator, in contact), False: none (off the
        road), None: clipped at 0 (outputs over both).
        """
        total, gravity = self._k[0], self._k[5]
        t = corner_terms(self.geometry, theta, xp)
        m12, m22, v1, v2 = self.inertia_terms(t)
        rate2 = arm_rate * arm_rate
        c1, c2 = v1 * rate2, v2 * rate2
        f = self.forces(t, heave, heave_rate, arm_rate, road_height, road_rate, force, xp,
                        contact)
        pz = t.patch_rate[1]
        tyre = f.tyre
        strut = f.strut
        q1 = -gravity * total + tyre - c1
        q2 = -gravity * m12 + strut * t.strut_rate + tyre * pz - c2
        det = total * m22 - m12 * m12
        return ((m22 * q1 - m12 * q2) / det, (total * q2 - m12 * q1) / det)

    def inertia_terms(self, t: CornerTerms) -> tuple[Any, Any, Any, Any]:
        """
        Return M12, M22 and the velocity-product terms per theta'^2, (c1, c2) / theta'^2.

        M11 is the total mass (constant).
        """
        m_arm, i_arm, m_wheel, i_wheel = self._k[1:5]
        (gy, gz), (gyy, gzz) = t.arm_center_rate, t.arm_center_curvature
        (wy, wz), (wyy, wzz) = t.wheel_rate, t.wheel_curvature
        return (m_arm * gz + m_wheel * wz,
                m_arm * (gy * gy + gz * gz) + i_arm + m_wheel * (wy * wy + wz * wz)
                + i_wheel * t.omega * t.omega,
                m_arm * gzz + m_wheel * wzz,
                m_arm * (gy * gyy + gz * gzz) + m_wheel * (wy * wyy + wz * wzz)
                + i_wheel * t.omega * t.omega_rate)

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
An independent solution of the quarter car: Newton-Euler with constraint forces (a DAE).

Nothing of :mod:`iscm_ros.ride` or of the corner's closed form is used.  Three rigid
bodies in the front view, corner frame (outboard y, z): the body (heave z_b only), the
lower arm (y, z, angle of its centre) and the knuckle (y, z of wheel_center, angle),
seven coordinates and five constraints -- the arm on its body pivot (2), the ball joint
shared by arm and knuckle (2), strut_top on the knuckle's strut axis (1).  The index-3
DAE is reduced to index 1: [M G^T; G 0] [x''; -lambda] = [f; -gamma - 2 a g' - a^2 g]
(Baumgarte, a = :data:`BAUMGARTE`, only pulls drift back), G and gamma read off the
constraint accelerations, which are affine in x''.  Forces: gravity, the strut force
F e3 on the knuckle at strut_bottom and -F e3 on the body at strut_top (F = spring +
damper, L and dL/dt measured on the poses), the tyre force vertical at contact_patch,
switched by terminal events as the model does.  Integrated by DOP853 at tight
tolerance.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

BAUMGARTE = 10.0


def _rot(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _perp(v):
    return np.array([-v[1], v[0]])


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


class NewtonEulerQuarterCar:
    """The quarter car of ``corner`` and ``p`` (QuarterCarParameters) as a constrained DAE."""

    def __init__(self, corner, p, free_length):
        self.corner, self.p, self.free_length = corner, p, free_length
        hp = corner.hardpoints
        o, a, c, s, w, pt = (np.array(hp.outboard(n)) for n in (
            'lower_arm_inboard', 'lower_ball_joint', 'strut_top', 'strut_bottom',
            'wheel_center', 'contact_patch'))
        self.o, self.c, self.w0, self.p0 = o, c, w, pt
        g0 = 0.5 * (o + a)
        self.arm_angle0 = math.atan2(*(a - o)[::-1])
        axis = (s - c) / np.linalg.norm(s - c)
        self.knuckle_angle0 = math.atan2(axis[1], axis[0])
        ra, rk = _rot(-self.arm_angle0), _rot(-self.knuckle_angle0)
        self.arm_o, self.arm_a = ra @ (o - g0), ra @ (a - g0)
        self.kn_a, self.kn_s, self.kn_p = rk @ (a - w), rk @ (s - w), rk @ (pt - w)
        self.mass = np.diag([p.sprung_mass, p.lower_arm_mass, p.lower_arm_mass,
                             p.lower_arm_inertia, p.unsprung_mass, p.unsprung_mass,
                             p.unsprung_inertia])
        self.x0 = np.array([0.0, *g0, self.arm_angle0, *w, self.knuckle_angle0])
        self.tyre0 = (p.sprung_mass + p.lower_arm_mass + p.unsprung_mass) * p.gravity

    # -- poses ----------------------------------------------------------------
    def pose(self, x):
        """World (corner-frame) points of a configuration: O_body, C_body, O/A arm, A/S/P."""
        zb, ga, arm, wk, kn = x[0], x[1:3], x[3], x[4:6], x[6]
        ra, rk = _rot(arm), _rot(kn)
        return {'o_body': self.o + [0.0, zb], 'c_body': self.c + [0.0, zb],
                'o_arm': ga + ra @ self.arm_o, 'a_arm': ga + ra @ self.arm_a,
                'a_kn': wk + rk @ self.kn_a, 's_kn': wk + rk @ self.kn_s,
                'p_kn': wk + rk @ self.kn_p, 'e': rk @ [1.0, 0.0], 'w': wk}

    def _point_motion(self, ref_acc, angle, omega, alpha, local):
        r = _rot(angle) @ local
        return ref_acc + alpha * _perp(r) - omega * omega * r

    def constraints(self, x):
        """Return the five position constraints."""
        q = self.pose(x)
        return np.concatenate([q['o_arm'] - q['o_body'], q['a_arm'] - q['a_kn'],
                               [_cross(q['c_body'] - q['s_kn'], q['e'])]])

    def constraint_velocities(self, x, v):
        """d/dt of :meth:`constraints`."""
        zero = np.zeros(7)
        return self.constraint_accelerations(x, zero, v, velocity=True)

    def constraint_accelerations(self, x, v, acc, velocity=False):
        """Second derivatives of the constraints (first if ``velocity``: acc is v)."""
        if velocity:  # the same formulas with no omega^2 terms, rates in place of accelerations
            v, acc = np.zeros(7), acc
        zb_a, ga_a, arm_a, wk_a, kn_a = acc[0], acc[1:3], acc[3], acc[4:6], acc[6]
        arm_w, kn_w = v[3], v[6]
        arm, kn = x[3], x[6]
        o_arm = self._point_motion(ga_a, arm, arm_w, arm_a, self.arm_o)
        a_arm = self._point_motion(ga_a, arm, arm_w, arm_a, self.arm_a)
        a_kn = self._point_motion(wk_a, kn, kn_w, kn_a, self.kn_a)
        s_kn = self._point_motion(wk_a, kn, kn_w, kn_a, self.kn_s)
        body = np.array([0.0, zb_a])
        q = self.pose(x)
        d = q['c_body'] - q['s_kn']
        e = q['e']
        if velocity:
            strut = _cross(body - s_kn, e) + _cross(d, kn_a * _perp(e))
        else:
            vel = self._velocities(x, v)
            d_dot = vel['c_body'] - vel['s_kn']
            e_dot = kn_w * _perp(e)
            e_acc = kn_a * _perp(e) - kn_w * kn_w * e
            strut = _cross(body - s_kn, e) + 2.0 * _cross(d_dot, e_dot) + _cross(d, e_acc)
        return np.concatenate([o_arm - body, a_arm - a_kn, [strut]])

    def _velocities(self, x, v):
        q = self.pose(x)
        kn_w = v[6]
        wk_v = v[4:6]
        return {'c_body': np.array([0.0, v[0]]),
                's_kn': wk_v + kn_w * _perp(q['s_kn'] - q['w']),
                'p_kn': wk_v + kn_w * _perp(q['p_kn'] - q['w'])}

    # -- forces -----------------------------------------------------------------
    def strut(self, x, v):
        """Strut length, its rate, and the spring and damper forces."""
        q, vel = self.pose(x), self._velocities(x, v)
        d = q['s_kn'] - q['c_body']
        length = float(d @ q['e'])
        rate = float((vel['s_kn'] - vel['c_body']) @ q['e'] + d @ (v[6] * _perp(q['e'])))
        damping = self.p.damper_bump if rate < 0.0 else self.p.damper_rebound
        return length, rate, self.p.spring_rate * (self.free_length - length), -damping * rate

    def tyre(self, x, v, road_height, road_rate):
        """Return the tyre force if it could pull, F_t0 + k_t (r - dz_P) + c_t (r' - z_P')."""
        q, vel = self.pose(x), self._velocities(x, v)
        return (self.tyre0 + self.p.tyre_rate * (road_height - (q['p_kn'][1] - self.p0[1]))
                + self.p.tyre_damping * (road_rate - vel['p_kn'][1]))

    def applied(self, x, v, tyre_force):
        """Generalised applied forces on the seven coordinates."""
        p, q = self.p, self.pose(x)
        _, _, spring, damper = self.strut(x, v)
        force = (spring + damper) * q['e']
        f = np.array([-p.sprung_mass * p.gravity, 0.0, -p.lower_arm_mass * p.gravity, 0.0,
                      0.0, -p.unsprung_mass * p.gravity, 0.0])
        f[0] += -force[1]
        f[4:6] += force
        f[6] += _cross(q['s_kn'] - q['w'], force)
        f[5] += tyre_force
        f[6] += _cross(q['p_kn'] - q['w'], [0.0, tyre_force])
        return f

    def accelerations(self, x, v, tyre_force):
        """Solve the index-1 system for x''."""
        gamma = self.constraint_accelerations(x, v, np.zeros(7))
        jac = np.column_stack([self.constraint_accelerations(x, v, np.eye(7)[i]) - gamma
                               for i in range(7)])
        stab = 2.0 * BAUMGARTE * self.constraint_velocities(x, v) \
            + BAUMGARTE ** 2 * self.constraints(x)
        system = np.block([[self.mass, -jac.T], [jac, np.zeros((5, 5))]])
        rhs = np.concatenate([self.applied(x, v, tyre_force), -gamma - stab])
        return np.linalg.solve(system, rhs)[:7]

    # -- states from the corner's arm angle ----------------------------------------
    def configuration(self, heave, corner_points):
        """Coordinates of a pose given by corner.points(theta) and the heave."""
        side = self.corner.hardpoints.side_sign
        o = np.array(corner_points.lower_arm_inboard) * [side, 1.0]
        a = np.array(corner_points.lower_ball_joint) * [side, 1.0]
        c = np.array(corner_points.strut_top) * [side, 1.0]
        s = np.array(corner_points.strut_bottom) * [side, 1.0]
        w = np.array(corner_points.wheel_center) * [side, 1.0]
        lift = np.array([0.0, heave])
        axis = s - c
        return np.array([heave, *(0.5 * (o + a) + lift), math.atan2(*(a - o)[::-1]),
                         *(w + lift), math.atan2(axis[1], axis[0])])

    def simulate(self, x0, v0, road, end, times, rtol=1e-12, atol=1e-13):
        """Integrate from (x0, v0) to ``end`` with lift-off/landing events; states at times."""
        y = np.concatenate([x0, v0])
        t0, contact = 0.0, True
        out_t, out_y = [], []
        breaks = sorted(b for b in road.breakpoints if 0.0 < b < end) + [end]
        for stop in breaks:
            while t0 < stop:
                def rhs(t, s, contact=contact):
                    x, v = s[:7], s[7:]
                    ft = self.tyre(x, v, road.height(t), road.rate(t)) if contact else 0.0
                    return np.concatenate([v, self.accelerations(x, v, ft)])

                def event(t, s):
                    return self.tyre(s[:7], s[7:], road.height(t), road.rate(t))

                event.terminal, event.direction = True, (-1.0 if contact else 1.0)
                pending = times[(times > t0) & (times <= stop)]
                result = solve_ivp(rhs, (t0, stop), y, method='DOP853', rtol=rtol, atol=atol,
                                   t_eval=np.append(pending, stop) if
                                   (not pending.size or pending[-1] != stop) else pending,
                                   events=event)
                keep = result.t <= stop
                ts, ys = result.t[keep], result.y[:, keep]
                if result.status == 1:
                    out_t.append(ts)
                    out_y.append(ys)
                    t0, y, contact = float(result.t_events[0][0]), result.y_events[0][0], \
                        not contact
                else:
                    mask = np.isin(ts, pending)
                    out_t.append(ts[mask])
                    out_y.append(ys[:, mask])
                    t0, y = stop, result.y[:, -1]
        return np.concatenate(out_t), np.hstack(out_y)

    def outputs(self, states, road_heights, road_rates):
        """Heave, wheel travel, strut length, strut force, tyre force (clipped) per state."""
        rows = []
        for s, r, rr in zip(states.T, road_heights, road_rates):
            x, v = s[:7], s[7:]
            length, _, spring, damper = self.strut(x, v)
            tyre = max(0.0, self.tyre(x, v, r, rr))
            rows.append([x[0], x[5] - x[0] - self.w0[1], length, spring + damper, tyre])
        return np.array(rows).T

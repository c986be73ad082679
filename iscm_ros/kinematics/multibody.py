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
Numerical multibody model of the ISCM, the package's stand-in for ADAMS.

Deliberately independent of :mod:`iscm_ros.kinematics.closed_form`: three bodies in
absolute coordinates q = (x2, y2, phi2, x3, y3, phi3, x4, y4, phi4), revolute joints at
O, C and A, a translational joint at B and a driver phi2 = theta2(t); positions by
Newton-Raphson on Phi(q, t) = 0 (cold start by a homotopy in L4 from 0), velocities from
Phi_q q' = -Phi_t, accelerations from Phi_q q'' = gamma (Haug 1989, Nikravesh 1988).
The bodies, constraint equations, gamma terms and read-out are derived in
docs/kinematics.md, section "Multibody model".  Pure NumPy, ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math
from typing import Dict, Optional, Sequence, Tuple

from iscm_ros.kinematics.geometry import Geometry
import numpy as np

__all__ = [
    'MultibodyConvergenceError',
    'MultibodySolution',
    'MultibodySolver',
    'solve_numerical_array',
    'STATE_FIELDS',
]

_N_COORDS = 9
_TWO_PI = 2.0 * math.pi
_HOMOTOPY_STEPS = (4, 16, 64)


class MultibodyConvergenceError(RuntimeError):
    """The Newton-Raphson position analysis did not converge."""


@dataclass(frozen=True)
class MultibodySolution:
    """
    Kinematic state of the ISCM from the multibody model.

    Attributes
    ----------
    crank_angle, crank_velocity, crank_acceleration:
        theta2 (wrapped to (-pi, pi]) [rad], omega2 [rad/s], alpha2
        [rad/s^2], as given.
    slider_angle, slider_angular_velocity, slider_angular_acceleration:
        theta4 (wrapped to (-pi, pi]) [rad], omega4 [rad/s], alpha4
        [rad/s^2].
    coupler_length, coupler_velocity, coupler_acceleration:
        L3 [m] (distance B->A, > 0) and its first and second time
        derivatives [m/s], [m/s^2].
    residual:
        max |Phi| at the solution [m], the angular constraints (relative
        angle, driver) counted as arc length at radius L1.
    iterations:
        Newton iterations spent, homotopy steps included.
    coordinates:
        The nine generalized coordinates (x2, y2, phi2, x3, y3, phi3, x4,
        y4, phi4), usable as a warm-start guess.

    """

    crank_angle: float
    crank_velocity: float
    crank_acceleration: float
    slider_angle: float
    slider_angular_velocity: float
    slider_angular_acceleration: float
    coupler_length: float
    coupler_velocity: float
    coupler_acceleration: float
    residual: float
    iterations: int
    coordinates: Tuple[float, ...]


#: Names of the nine kinematic state fields of :class:`MultibodySolution` (its leading
#: fields; the solver's own names, which a test checks against the closed form's).
STATE_FIELDS = tuple(field.name for field in fields(MultibodySolution))[:9]


def _wrap(angle: float) -> float:
    """Wrap an angle to (-pi, pi]."""
    wrapped = math.pi - ((math.pi - angle) % _TWO_PI)
    if wrapped <= -math.pi:
        wrapped += _TWO_PI
    return wrapped


def _rot(phi: float) -> np.ndarray:
    """Return the planar rotation matrix A(phi)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def _perp(v: np.ndarray) -> np.ndarray:
    """Return R v, the vector v rotated by +90 deg."""
    return np.array([-v[1], v[0]])


class _Model:
    """Constraint equations of the ISCM for one slider offset (may be 0)."""

    def __init__(self, ground_length: float, crank_length: float,
                 slider_offset: float, branch_sign: float) -> None:
        self.l1 = ground_length
        self.sp_o = np.array([-0.5 * crank_length, 0.0])
        self.sp_a = np.array([0.5 * crank_length, 0.0])
        self.sp_c = np.array([-0.5 * slider_offset, 0.0])
        self.sp_b = np.array([0.5 * slider_offset, 0.0])
        self.rel_angle = branch_sign * 0.5 * math.pi

    def _parts(self, q: np.ndarray):
        """Return rotated point vectors, coupler axes and d = r_B - r_3."""
        a2, a3, a4 = _rot(q[2]), _rot(q[5]), _rot(q[8])
        s_o, s_a = a2 @ self.sp_o, a2 @ self.sp_a
        s_c, s_b = a4 @ self.sp_c, a4 @ self.sp_b
        u3, n3 = a3[:, 0], a3[:, 1]
        d = q[6:8] + s_b - q[3:5]
        return s_o, s_a, s_c, s_b, u3, n3, d

    def phi(self, q: np.ndarray, theta2: float) -> np.ndarray:
        """Evaluate the constraint vector Phi(q, t)."""
        s_o, s_a, s_c, _s_b, _u3, n3, d = self._parts(q)
        out = np.empty(_N_COORDS)
        out[0:2] = q[0:2] + s_o
        out[2:4] = q[6:8] + s_c - np.array([self.l1, 0.0])
        out[4:6] = q[0:2] + s_a - q[3:5]
        out[6] = q[5] - q[8] - self.rel_angle
        out[7] = n3 @ d
        out[8] = q[2] - theta2
        return out

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Evaluate Phi_q analytically."""
        s_o, s_a, s_c, s_b, _u3, n3, d = self._parts(q)
        jac = np.zeros((_N_COORDS, _N_COORDS))
        eye = np.eye(2)
        jac[0:2, 0:2] = eye
        jac[0:2, 2] = _perp(s_o)
        jac[2:4, 6:8] = eye
        jac[2:4, 8] = _perp(s_c)
        jac[4:6, 0:2] = eye
        jac[4:6, 2] = _perp(s_a)
        jac[4:6, 3:5] = -eye
        jac[6, 5] = 1.0
        jac[6, 8] = -1.0
        jac[7, 3:5] = -n3
        jac[7, 5] = _perp(n3) @ d
        jac[7, 6:8] = n3
        jac[7, 8] = n3 @ _perp(s_b)
        jac[8, 2] = 1.0
        return jac

    def gamma(self, q: np.ndarray, qd: np.ndarray,
              crank_acceleration: float) -> np.ndarray:
        """Evaluate the right-hand side of the acceleration equations."""
        s_o, s_a, s_c, s_b, _u3, n3, d = self._parts(q)
        w2, w3, w4 = qd[2], qd[5], qd[8]
        d_dot = qd[6:8] + w4 * _perp(s_b) - qd[3:5]
        out = np.empty(_N_COORDS)
        out[0:2] = s_o * w2 ** 2
        out[2:4] = s_c * w4 ** 2
        out[4:6] = s_a * w2 ** 2
        out[6] = 0.0
        out[7] = (w3 ** 2 * (n3 @ d) - 2.0 * w3 * (_perp(n3) @ d_dot)
                  + w4 ** 2 * (n3 @ s_b))
        out[8] = crank_acceleration
        return out

    def scaled_residual(self, phi: np.ndarray) -> float:
        """Return max |Phi| with lengths divided by L1 (angles as they are)."""
        lengths = np.abs(phi[[0, 1, 2, 3, 4, 5, 7]]).max() / self.l1
        angles = max(abs(phi[6]), abs(phi[8]))
        return float(max(lengths, angles))

    def coupler_readout(self, q: np.ndarray, qd: np.ndarray,
                        qdd: np.ndarray) -> Tuple[float, float, float]:
        """Return L3 and its first two time derivatives."""
        _s_o, _s_a, _s_c, s_b, u3, _n3, d = self._parts(q)
        w3, w4 = qd[5], qd[8]
        ru3 = _perp(u3)
        d_dot = qd[6:8] + w4 * _perp(s_b) - qd[3:5]
        d_ddot = qdd[6:8] + qdd[8] * _perp(s_b) - w4 ** 2 * s_b - qdd[3:5]
        length = -(u3 @ d)
        velocity = -w3 * (ru3 @ d) - u3 @ d_dot
        acceleration = -(qdd[5] * (ru3 @ d) - w3 ** 2 * (u3 @ d)
                         + 2.0 * w3 * (ru3 @ d_dot) + u3 @ d_ddot)
        return float(length), float(velocity), float(acceleration)


def _newton(model: _Model, q0: np.ndarray, theta2: float, tolerance: float,
            max_iterations: int) -> Tuple[np.ndarray, int]:
    """Solve Phi(q) = 0 from q0; return (q, iterations) or raise."""
    q = np.array(q0, dtype=float)
    residual = math.inf
    for iteration in range(max_iterations + 1):
        phi = model.phi(q, theta2)
        residual = model.scaled_residual(phi)
        if not math.isfinite(residual):
            break
        if residual <= tolerance:
            return q, iteration
        if iteration == max_iterations:
            break
        try:
            q = q - np.linalg.solve(model.jacobian(q), phi)
        except np.linalg.LinAlgError as exc:
            raise MultibodyConvergenceError(
                f'multibody position analysis: singular constraint Jacobian '
                f'at theta2 = {theta2!r} rad after {iteration} iterations'
            ) from exc
    raise MultibodyConvergenceError(
        f'multibody position analysis did not converge at theta2 = '
        f'{theta2!r} rad: scaled residual {residual!r} > tolerance '
        f'{tolerance!r} after {max_iterations} Newton iterations')


class MultibodySolver:
    """
    Newton-Raphson multibody solver for one ISCM geometry.

    Consecutive calls to :meth:`solve` warm-start from the previous
    solution and fall back to the slider-offset homotopy when the warm
    start fails or lands on the spurious L3 < 0 assembly.

    Parameters
    ----------
    geometry:
        Link lengths and assembly branch.
    tolerance:
        Convergence threshold on max |Phi|, lengths relative to L1.
    max_iterations:
        Newton iteration cap per position solve (per homotopy step).

    """

    def __init__(self, geometry: Geometry, tolerance: float = 1e-14,
                 max_iterations: int = 50) -> None:
        if not isinstance(geometry, Geometry):
            raise TypeError(f'geometry must be a Geometry, got {geometry!r}')
        if not (math.isfinite(tolerance) and tolerance > 0.0):
            raise ValueError(f'tolerance = {tolerance!r}: must be finite and > 0')
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) \
                or max_iterations < 1:
            raise ValueError(f'max_iterations = {max_iterations!r}: must be an int >= 1')
        self.geometry = geometry
        self.tolerance = float(tolerance)
        self.max_iterations = max_iterations
        self._model = _Model(geometry.ground_length, geometry.crank_length,
                             geometry.slider_offset, geometry.branch_sign)
        self._previous: Optional[np.ndarray] = None

    def reset(self) -> None:
        """Forget the previous solution, so the next solve starts cold."""
        self._previous = None

    def _cold_start(self, theta2: float) -> Tuple[np.ndarray, int]:
        """Assemble from L4 = 0 and raise L4 to its target (homotopy)."""
        geo = self.geometry
        l1, l2, l4 = geo.ground_length, geo.crank_length, geo.slider_offset
        sign = geo.branch_sign
        a = np.array([l2 * math.cos(theta2), l2 * math.sin(theta2)])
        phi3 = math.atan2(a[1], a[0] - l1)
        q_start = np.array([0.5 * a[0], 0.5 * a[1], theta2,
                            a[0], a[1], phi3,
                            l1, 0.0, phi3 - sign * 0.5 * math.pi])
        error: Optional[MultibodyConvergenceError] = None
        for steps in _HOMOTOPY_STEPS:
            q, total = q_start, 0
            try:
                for offset in np.linspace(0.0, l4, steps + 1)[1:]:
                    model = _Model(l1, l2, float(offset), sign)
                    q, used = _newton(model, q, theta2, self.tolerance,
                                      self.max_iterations)
                    total += used
            except MultibodyConvergenceError as exc:
                error = exc
                continue
            if self._model.coupler_readout(q, np.zeros(9), np.zeros(9))[0] > 0.0:
                return q, total
        raise MultibodyConvergenceError(
            f'multibody assembly failed at theta2 = {theta2!r} rad for {geo!r}: '
            f'slider-offset homotopy did not converge ({error})')

    def _warm_start(self, guess: np.ndarray, theta2: float) -> Optional[Tuple[np.ndarray, int]]:
        """Newton from a guess; None unless it converges with L3 > 0."""
        if guess.shape != (_N_COORDS,) or not np.all(np.isfinite(guess)):
            return None
        # Drive phi2 to the 2*pi image of theta2 nearest the guess.
        target = theta2 + _TWO_PI * round((guess[2] - theta2) / _TWO_PI)
        try:
            q, used = _newton(self._model, guess, target, self.tolerance,
                              self.max_iterations)
        except MultibodyConvergenceError:
            return None
        if not self._model.coupler_readout(q, np.zeros(9), np.zeros(9))[0] > 0.0:
            return None
        return q, used

    def solve(self, crank_angle: float, crank_velocity: float,
              crank_acceleration: float,
              guess: Optional[Sequence[float]] = None) -> MultibodySolution:
        """
        Solve positions, velocities and accelerations at one crank state.

        Parameters
        ----------
        crank_angle, crank_velocity, crank_acceleration:
            theta2 [rad], omega2 [rad/s], alpha2 [rad/s^2].
        guess:
            Optional nine coordinates to start Newton from (e.g.
            :attr:`MultibodySolution.coordinates`); by default the previous
            solution of this solver, or a cold start if there is none.

        Returns
        -------
        MultibodySolution
            The state; its ``coordinates`` have phi2 and phi4 wrapped.

        Raises
        ------
        MultibodyConvergenceError
            If the position analysis does not converge.

        """
        values = (crank_angle, crank_velocity, crank_acceleration)
        if not all(math.isfinite(float(v)) for v in values):
            raise ValueError(f'crank state {values!r}: all values must be finite')
        theta2 = _wrap(float(crank_angle))
        omega2, alpha2 = float(crank_velocity), float(crank_acceleration)
        start = self._previous if guess is None else np.asarray(guess, dtype=float)
        result = None if start is None else self._warm_start(start, theta2)
        if result is None:
            result = self._cold_start(theta2)
        q, iterations = result
        # Normalize: wrap phi2, and phi4 with phi3 shifted by the same 2*pi.
        q = q.copy()
        q[2] = theta2
        shift = _TWO_PI * round((q[8] - _wrap(q[8])) / _TWO_PI)
        q[5] -= shift
        q[8] -= shift
        model = self._model
        # Re-converge: a large 2*pi shift costs digits (usually 0 iterations).
        q, polish = _newton(model, q, theta2, self.tolerance, self.max_iterations)
        iterations += polish
        phi = model.phi(q, theta2)
        jac = model.jacobian(q)
        rhs = np.zeros(_N_COORDS)
        rhs[8] = omega2
        qd = np.linalg.solve(jac, rhs)
        qdd = np.linalg.solve(jac, model.gamma(q, qd, alpha2))
        length, velocity, acceleration = model.coupler_readout(q, qd, qdd)
        self._previous = q
        return MultibodySolution(
            crank_angle=theta2, crank_velocity=omega2, crank_acceleration=alpha2,
            slider_angle=_wrap(float(q[8])),
            slider_angular_velocity=float(qd[8]),
            slider_angular_acceleration=float(qdd[8]),
            coupler_length=length, coupler_velocity=velocity,
            coupler_acceleration=acceleration,
            residual=model.scaled_residual(phi) * model.l1, iterations=iterations,
            coordinates=tuple(float(v) for v in q))


def solve_numerical_array(geometry: Geometry, crank_angle, crank_velocity,
                          crank_acceleration) -> Dict[str, np.ndarray]:
    """
    Solve the multibody model over broadcast arrays of crank states.

    One :class:`MultibodySolver` is looped over the states in C order, each
    solve warm-starting from the previous one.

    Parameters
    ----------
    geometry:
        Link lengths and assembly branch.
    crank_angle, crank_velocity, crank_acceleration:
        theta2 [rad], omega2 [rad/s], alpha2 [rad/s^2]; scalars or arrays,
        broadcast against each other.

    Returns
    -------
    dict of str to numpy.ndarray
        One array of the broadcast shape per name in :data:`STATE_FIELDS`.

    """
    angle, velocity, acceleration = np.broadcast_arrays(
        np.asarray(crank_angle, dtype=float),
        np.asarray(crank_velocity, dtype=float),
        np.asarray(crank_acceleration, dtype=float))
    solver = MultibodySolver(geometry)
    out = {name: np.empty(angle.shape) for name in STATE_FIELDS}
    for index in np.ndindex(angle.shape):
        solution = solver.solve(angle[index], velocity[index], acceleration[index])
        for name in STATE_FIELDS:
            out[name][index] = getattr(solution, name)
    return out

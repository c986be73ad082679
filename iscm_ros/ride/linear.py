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
The quarter car linearised about its static equilibrium: modes, wheel and ride rate.

:func:`linearise` differentiates the right-hand side (h', theta', h'', theta'') by
central differences about the equilibrium on a flat road, with the damper at the mean of
``damper.bump`` and ``damper.rebound`` and the tyre in contact, giving x' = A x + B r +
B_d r'.  Its eigenvalues lambda give the modes: natural frequency |lambda| / 2 pi [Hz]
and damping ratio -Re(lambda) / |lambda|, ascending in frequency (body, then wheel hop).

Wheel rate: the vertical force at the contact patch that holds the strut force, body
fixed, F_w(theta) = -F_s(theta) L'(theta) / P_z'(theta) with F_s = k (L_free - L),
differentiated in the patch height z_P:

    K_w = k (L' / P_z')^2 - F_s (L'' P_z' - L' P_z'') / P_z'^3,

the first term the spring through the motion ratio L' / P_z', the second the geometric
stiffness of the static strut force F_s turning with the linkage (gravity on the
unsprung parts left out).  Ride rate: the wheel rate in series with the tyre,
K_r = K_w k_t / (K_w + k_t).  ROS-free.
"""

from __future__ import annotations

from dataclasses import replace
import math
from typing import NamedTuple, Optional

from iscm_ros.ride.dynamics import QuarterCar
from iscm_ros.ride.static import static_equilibrium, StaticEquilibrium
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
#: Central-difference steps: h [m], theta [rad], h' [m/s], theta' [rad/s], r [m], r' [m/s].
STEPS = (1e-7, 1e-7, 1e-6, 1e-6, 1e-7, 1e-6)


class Mode(NamedTuple):
    """One mode of the linearised quarter car."""

    frequency: float
    """Undamped natural frequency |lambda| / 2 pi [Hz]."""
    damping_ratio: float
    """-Re(lambda) / |lambda| [-]."""


class Linearisation(NamedTuple):
    """x' = A x + B r + B_d r' about ``rest`` (x = h, theta, h', theta' from rest)."""

    a: Array
    b: Array
    b_rate: Array
    rest: StaticEquilibrium
    model: QuarterCar
    """The model with the mean damper (bump = rebound) it was taken on."""


def mean_damper_model(model: QuarterCar) -> QuarterCar:
    """Return the same quarter car with both damper coefficients at their mean."""
    p = model.parameters
    mean = 0.5 * (p.damper_bump + p.damper_rebound)
    return QuarterCar(model.corner, replace(p, damper_bump=mean, damper_rebound=mean,
                                            spring_free_length=model.free_length))


def linearise(model: QuarterCar, rest: Optional[StaticEquilibrium] = None) -> Linearisation:
    """Linearise the equations of motion about ``rest`` (default: on a flat road)."""
    rest = rest or static_equilibrium(model)
    mean = mean_damper_model(model)
    base = np.array([rest.body_heave, rest.arm_angle, 0.0, 0.0, 0.0, 0.0])

    def rhs(v: Array) -> Array:
        h, theta, hv, thetav, r, rv = (float(x) for x in v)
        ha, thetaa = mean.accelerations(theta, h, hv, thetav, r, rv, 0.0, True)
        return np.array([hv, thetav, ha, thetaa])

    jacobian = np.empty((4, 6))
    for column, step in enumerate(STEPS):
        delta = np.zeros(6)
        delta[column] = step
        jacobian[:, column] = (rhs(base + delta) - rhs(base - delta)) / (2.0 * step)
    return Linearisation(jacobian[:, :4], jacobian[:, 4], jacobian[:, 5], rest, mean)


def modes(linear: Linearisation) -> list[Mode]:
    """Return the modes of ``linear``, ascending in frequency (overdamped pairs by size)."""
    values = np.linalg.eigvals(linear.a)
    oscillating = [v for v in values if v.imag > 0.0]
    real = sorted((v.real for v in values if v.imag == 0.0), key=abs)
    found = [(abs(v), -v.real / abs(v)) for v in oscillating]
    for first, second in zip(real[0::2], real[1::2]):
        natural = math.sqrt(first * second)
        found.append((natural, -(first + second) / (2.0 * natural)))
    return [Mode(w / (2.0 * math.pi), zeta) for w, zeta in sorted(found)]


def linear_modes(model: QuarterCar) -> list[Mode]:
    """Return the body and wheel-hop modes about the flat-road equilibrium."""
    return modes(linearise(model))


def wheel_rate(model: QuarterCar, rest: Optional[StaticEquilibrium] = None) -> float:
    """Return the wheel rate [N/m] at the contact patch about ``rest`` (geometric incl.)."""
    rest = rest or static_equilibrium(model)
    t = model.terms(rest.arm_angle)
    spring = model.parameters.spring_rate * (model.free_length - t.strut_length)
    pz, pzz = t.patch_rate[1], t.patch_curvature[1]
    return (model.parameters.spring_rate * (t.strut_rate / pz) ** 2
            - spring * (t.strut_curvature * pz - t.strut_rate * pzz) / pz ** 3)


def ride_rate(model: QuarterCar, rest: Optional[StaticEquilibrium] = None) -> float:
    """Return the ride rate [N/m]: the wheel rate in series with the tyre."""
    wheel = wheel_rate(model, rest)
    tyre = model.parameters.tyre_rate
    return wheel * tyre / (wheel + tyre)


def frequency_response(linear: Linearisation, frequencies: Array) -> tuple[Array, Array]:
    """
    Return the transmissibilities of the road input at ``frequencies`` [Hz].

    Body acceleration over road acceleration, |h''| / |r''| [-], and the dynamic tyre
    load over k_t times the road amplitude, |dF_t| / (k_t |r|) [-].
    """
    p = linear.model.parameters
    pz = linear.model.terms(linear.rest.arm_angle).patch_rate[1]
    body, tyre = [], []
    for frequency in np.asarray(frequencies, dtype=np.float64):
        s = 2j * math.pi * frequency
        x = np.linalg.solve(s * np.eye(4) - linear.a, linear.b + s * linear.b_rate)
        patch = x[0] + pz * x[1]
        body.append(abs(s * x[2]) / abs(s * s) if frequency else 1.0)
        load = (p.tyre_rate + s * p.tyre_damping) * (1.0 - patch)
        tyre.append(abs(load) / p.tyre_rate)
    return np.array(body), np.array(tyre)

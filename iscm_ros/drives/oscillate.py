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
The sine drive of a rig: x(t) = offset + amplitude sin(2 pi f t) and its exact derivatives.

One function, two users: ``iscm_node``'s ``oscillate`` mode (x = theta2 [rad], a crank
that rocks like a suspension arm) and ``macpherson_node``'s shaker (x = wheel travel [m]).
A pure function of t; ROS-free.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def sine_motion(offset: float, amplitude: float, frequency: float,
                time: float) -> tuple[float, float, float]:
    """
    Return (x, dx/dt, d^2x/dt^2) of offset + amplitude sin(2 pi frequency time).

    With w = 2 pi f: dx/dt = amplitude w cos(w t), d^2x/dt^2 = -amplitude w^2 sin(w t).
    Units: those of ``offset``; ``frequency`` in Hz, ``time`` in s.
    """
    angular = 2.0 * math.pi * frequency
    return sine_motion_at_phase(offset, amplitude, angular, angular * time)


def sine_motion_at_phase(offset: float, amplitude: float, angular_frequency: float,
                         phase: float) -> tuple[float, float, float]:
    """
    Return :func:`sine_motion` at ``phase`` = w t [rad], w = ``angular_frequency`` [rad/s].

    For a phase kept by an anchored timeline (exact over long runs, continuous across a
    change of frequency) instead of computed from t.
    """
    sine = amplitude * math.sin(phase)
    return (offset + sine, amplitude * angular_frequency * math.cos(phase),
            -angular_frequency * angular_frequency * sine)


def sine_motions(offset: float, amplitude: float, frequency: float, time: ArrayLike
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Vectorised :func:`sine_motion` over an array of times."""
    angular = 2.0 * math.pi * frequency
    phase = angular * np.asarray(time, dtype=np.float64)
    sine = amplitude * np.sin(phase)
    return offset + sine, amplitude * angular * np.cos(phase), -angular * angular * sine

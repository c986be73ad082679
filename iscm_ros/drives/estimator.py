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
Velocity and acceleration of a driven joint from its accepted samples.

Velocity: the message's when it carries one, else estimated; acceleration: always
estimated.  Each estimate is a finite difference over the header stamps, smoothed by a
first-order low-pass of cut-off fc (``drive.cutoff_frequency`` [Hz]), discretised by
backward Euler for the actual step dt of each sample (stable for any dt > 0):

  tau = 1 / (2 pi fc),   alpha = dt / (dt + tau),   y_k = y_(k-1) + alpha (u_k - y_(k-1)),

u_k = (x_k - x_(k-1)) / dt for the velocity, (v_k - v_(k-1)) / dt for the acceleration
(v = the velocity in use).  The first difference initialises y, so there is no start-up
ramp from 0.  For a signal slow against fc the velocity lags by tau + dt/2, the
acceleration by 2 tau + dt.  Readiness (:class:`Estimate` has None until then): the
velocity needs 2 samples (1 when the message carries it), the acceleration one more.
A gap longer than ``max_gap`` [s] (``drive.timeout``) restarts the count: a difference
over a silence is no rate.  Pure; ROS-free.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Optional


class Estimate(NamedTuple):
    """One sample's position, velocity and acceleration; None until enough samples exist."""

    position: float
    velocity: Optional[float]
    acceleration: Optional[float]
    velocity_estimated: bool
    """True when ``velocity`` is the estimate, False when it is the message's (or None)."""


def smoothing_factor(dt: float, cutoff_frequency: float) -> float:
    """Return alpha = dt / (dt + 1 / (2 pi fc)) of the backward-Euler low-pass."""
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_frequency))


class RateEstimator:
    """Filtered finite differences of one joint's position over its stamps."""

    def __init__(self, cutoff_frequency: float, max_gap: float) -> None:
        self.cutoff_frequency = cutoff_frequency
        self.max_gap_ns = max_gap * 1e9
        self.reset()

    def reset(self) -> None:
        """Forget every sample: the next one starts the count again."""
        self._stamp_ns: Optional[int] = None
        self._position = 0.0
        self._estimated_velocity: Optional[float] = None
        self._velocity: Optional[float] = None
        self._acceleration: Optional[float] = None

    def update(self, stamp_ns: int, position: float,
               velocity: Optional[float] = None) -> Estimate:
        """
        Add an accepted sample (stamps strictly increasing) and return its estimate.

        ``position`` must be continuous (unwrapped) for a revolute joint.
        """
        if self._stamp_ns is not None and stamp_ns - self._stamp_ns > self.max_gap_ns:
            self.reset()
        if self._stamp_ns is None:
            self._stamp_ns, self._position, self._velocity = stamp_ns, position, velocity
            return Estimate(position, velocity, None, False)
        dt = (stamp_ns - self._stamp_ns) * 1e-9
        alpha = smoothing_factor(dt, self.cutoff_frequency)
        raw_velocity = (position - self._position) / dt
        previous = self._estimated_velocity
        self._estimated_velocity = raw_velocity if previous is None \
            else previous + alpha * (raw_velocity - previous)
        used = self._estimated_velocity if velocity is None else velocity
        if self._velocity is not None:
            raw_acceleration = (used - self._velocity) / dt
            previous = self._acceleration
            self._acceleration = raw_acceleration if previous is None \
                else previous + alpha * (raw_acceleration - previous)
        self._stamp_ns, self._position, self._velocity = stamp_ns, position, used
        return Estimate(position, used, self._acceleration, velocity is None)

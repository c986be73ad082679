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
iscm_node's ``joint_state`` drive: one JointState sample in, one crank state or a refusal out.

The pipeline is gate -> (inverse) -> estimator.  On the crank joint the position is
theta2 (revolute, period 2 pi, any value); on the coupler joint it is L3, accepted within
[min_coupler_length, max_coupler_length] and turned into theta2 by
:func:`~iscm_ros.kinematics.inverse.crank_angle_from_coupler_length` on
``drive.crank_side``, continuous with the last accepted angle.  A message velocity of
the coupler becomes omega2 where it is observable, else omega2 is estimated.  The node
solves and publishes the returned crank state stamped with ``stamp_ns``, and publishes
nothing for a refusal.  Pure (every clock value is passed in); ROS-free.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

from iscm_ros.drives.followed_joint import FollowedJoint
from iscm_ros.drives.sample_gate import Sample, Verdict
from iscm_ros.interface import COUPLER_ROLE, CRANK_ROLE, JOINT_ROLES
from iscm_ros.kinematics.closed_form import TWO_PI
from iscm_ros.kinematics.geometry import Geometry
from iscm_ros.kinematics.inverse import (crank_angle_from_coupler_length,
                                         crank_velocity_from_coupler_velocity)


class CrankInput(NamedTuple):
    """An accepted drive sample as a crank state; None marks a field not yet estimated."""

    stamp_ns: int
    """The input's header stamp [ns]: the output's stamp."""
    crank_angle: float
    """theta2 [rad], continuous (unwrapped) over the samples."""
    crank_velocity: Optional[float]
    """omega2 [rad/s]."""
    crank_acceleration: Optional[float]
    """alpha2 [rad/s^2], always estimated."""
    velocity_estimated: bool
    """True when omega2 is the estimate, False when it comes from the message."""


class DriveResult(NamedTuple):
    """The gate's verdict and, when accepted, the crank state to publish."""

    crank: Optional[CrankInput]
    verdict: Verdict


class CrankDrive(FollowedJoint):
    """
    The joint_state drive of one iscm_node.

    ``role`` one of :data:`~iscm_ros.interface.JOINT_ROLES`; ``crank_side`` the
    ``drive.*`` parameter; the rest as :class:`~iscm_ros.drives.followed_joint.FollowedJoint`.
    """

    roles = JOINT_ROLES
    result = DriveResult

    def __init__(self, geometry: Geometry, role: str, joint: str, crank_side: str,
                 timeout: float, cutoff_frequency: float, max_rate: float,
                 start_ns: int) -> None:
        super().__init__(role, joint, timeout, cutoff_frequency, max_rate, start_ns,
                         period=TWO_PI if role == CRANK_ROLE else None)
        self.crank_side = crank_side
        self._last_angle: Optional[float] = None
        self.set_geometry(geometry)

    def set_geometry(self, geometry: Geometry) -> None:
        """Take a new geometry (a runtime parameter change); the sample history stays."""
        self.geometry = geometry
        if self.role == COUPLER_ROLE:
            self.gate.lower = geometry.min_coupler_length
            self.gate.upper = geometry.max_coupler_length

    def _solve(self, stamp_ns: int, sample: Sample) -> CrankInput:
        velocity = sample.velocity
        if self.role == CRANK_ROLE:
            angle = sample.position
        else:
            angle = crank_angle_from_coupler_length(self.geometry, sample.position,
                                                    self.crank_side, self._last_angle)
            if velocity is not None:
                velocity, observable = crank_velocity_from_coupler_velocity(
                    self.geometry, angle, velocity)
                velocity = velocity if observable else None
        self._last_angle = angle
        estimate = self.estimator.update(stamp_ns, angle, velocity)
        return CrankInput(stamp_ns, angle, estimate.velocity, estimate.acceleration,
                          estimate.velocity_estimated)

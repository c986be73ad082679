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
macpherson_node's ``joint_state`` drive: one JointState sample in, one corner state out.

The analogue of :class:`~iscm_ros.drives.crank_drive.CrankDrive` for a MacPherson corner,
the same pipeline gate -> solve -> estimator.  The driven joint is either

* the lower arm (role ``'lower_arm'``, a rotary ride-height sensor): the position is the
  lower-arm angle [rad], accepted within the corner's ``lower_arm_angle_range`` and solved
  forward by :meth:`~iscm_ros.suspension.MacPhersonCorner.state`; or
* the strut (role ``'strut'``, a damper potentiometer): the position is the strut length
  [m], accepted within ``strut_length_range`` and solved by the closed-form inverse
  :meth:`~iscm_ros.suspension.MacPhersonCorner.state_at_strut_length`.  The corner has
  one branch (theta2 in (-pi, 0) over its whole travel, checked when it is built), so no
  branch parameter is needed and the length maps to one angle.

Both ranges are the travel limits ``[-travel.rebound, travel.bump]``.  The lower arm never
turns a full revolution, so the gate has no period.  The estimator runs on the lower-arm
angle in both cases.  A message velocity of the strut becomes the lower-arm rate by
d strut_length / d lower_arm_angle = -motion_ratio * d wheel_travel / d lower_arm_angle,
never zero over the travel (the corner refuses a range in which the strut stops changing
length).  The node publishes the returned state stamped with ``stamp_ns`` and nothing for
a refusal.  Pure (every clock value is passed in); ROS-free.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

from iscm_ros.drives.followed_joint import FollowedJoint
from iscm_ros.drives.sample_gate import Sample, Verdict
from iscm_ros.interface import CORNER_JOINT_ROLES, LOWER_ARM_ROLE
from iscm_ros.suspension.corner import CornerState, MacPhersonCorner


class CornerInput(NamedTuple):
    """An accepted drive sample as a corner state; None marks a rate not yet estimated."""

    stamp_ns: int
    """The input's header stamp [ns]: the output's stamp."""
    state: CornerState
    """The corner solved at the sample."""
    lower_arm_velocity: Optional[float]
    """d lower_arm_angle / dt [rad/s]."""
    lower_arm_acceleration: Optional[float]
    """d^2 lower_arm_angle / dt^2 [rad/s^2], always estimated."""
    velocity_estimated: bool
    """True when the velocity is the estimate, False when it comes from the message."""


class CornerDriveResult(NamedTuple):
    """The gate's verdict and, when accepted, the corner state to publish."""

    corner: Optional[CornerInput]
    verdict: Verdict


class CornerDrive(FollowedJoint):
    """
    The joint_state drive of one macpherson_node.

    ``role`` one of :data:`~iscm_ros.interface.CORNER_JOINT_ROLES`; the rest as
    :class:`~iscm_ros.drives.followed_joint.FollowedJoint` (``max_rate`` in rad/s for the
    lower arm, m/s for the strut).
    """

    roles = CORNER_JOINT_ROLES
    result = CornerDriveResult

    def __init__(self, corner: MacPhersonCorner, role: str, joint: str, timeout: float,
                 cutoff_frequency: float, max_rate: float, start_ns: int) -> None:
        super().__init__(role, joint, timeout, cutoff_frequency, max_rate, start_ns)
        self.set_corner(corner)

    def set_corner(self, corner: MacPhersonCorner) -> None:
        """Take a new corner (a runtime parameter change); the sample history stays."""
        self.corner = corner
        if self.role == LOWER_ARM_ROLE:
            self.gate.lower, self.gate.upper = corner.lower_arm_angle_range
        else:
            self.gate.lower, self.gate.upper = corner.strut_length_range

    def _solve(self, stamp_ns: int, sample: Sample) -> CornerInput:
        velocity = sample.velocity
        corner = self.corner
        if self.role == LOWER_ARM_ROLE:
            state = corner.state(sample.position)
        else:
            state = corner.state_at_strut_length(sample.position)
            if velocity is not None:
                velocity /= -state.motion_ratio * corner.wheel_travel_rate(
                    state.lower_arm_angle)
        estimate = self.estimator.update(stamp_ns, state.lower_arm_angle, velocity)
        return CornerInput(stamp_ns, state, estimate.velocity, estimate.acceleration,
                           estimate.velocity_estimated)

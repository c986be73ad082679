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
What every ``joint_state`` drive shares: the gate, the estimator, the limits, the input age.

A drive follows one joint of ``drive_joint_states``: :class:`FollowedJoint` refuses a
role outside its :attr:`~FollowedJoint.roles`, holds the
:class:`~iscm_ros.drives.sample_gate.SampleGate` (the subclass sets its range from its
mechanism) and the :class:`~iscm_ros.drives.estimator.RateEstimator`, takes new
``drive.timeout``/``cutoff_frequency``/``max_rate`` values and tells the age of the last
accepted input; :meth:`~FollowedJoint.offer` judges a message and hands an accepted
sample to the drive's own ``_solve``.  A drive
(:class:`~iscm_ros.drives.crank_drive.CrankDrive`,
:class:`~iscm_ros.drives.corner_drive.CornerDrive`) supplies that solve, its roles, its
result type and the gate's range from its mechanism.  Pure (every clock value is passed
in); ROS-free.
"""

from __future__ import annotations

import math
from typing import Any, Callable, ClassVar, Mapping, Optional, Sequence

from iscm_ros.drives.estimator import RateEstimator
from iscm_ros.drives.sample_gate import Sample, SampleGate, Verdict
from iscm_ros.drives.timeout import input_age, InputAge


class FollowedJoint:
    """
    The part of a joint_state drive that does not depend on the mechanism.

    ``role`` one of :attr:`roles`; ``joint`` (``drive.joint``), ``timeout``,
    ``cutoff_frequency`` and ``max_rate`` the ``drive.*`` parameters; ``start_ns`` the node
    clock when the drive starts; ``period`` the gate's, for a revolute joint that turns
    fully (None: the position is not wrapped).
    """

    #: The roles the followed joint may take (interface.JOINT_ROLES, CORNER_JOINT_ROLES).
    roles: ClassVar[Mapping[str, int]] = {}
    #: What :meth:`offer` returns: ``result(solved input or None, verdict)``.
    result: ClassVar[Callable[[Any, Verdict], Any]]

    def __init__(self, role: str, joint: str, timeout: float, cutoff_frequency: float,
                 max_rate: float, start_ns: int, period: Optional[float] = None) -> None:
        if role not in self.roles:
            raise ValueError(f'role = {role!r}: must be one of {tuple(self.roles)!r}')
        self.role = role
        self.timeout = timeout
        self.start_ns = start_ns
        self.last_receipt_ns: Optional[int] = None
        self.gate = SampleGate(joint, -math.inf, math.inf, max_rate, period=period)
        self.estimator = RateEstimator(cutoff_frequency, timeout)

    def set_limits(self, timeout: float, cutoff_frequency: float, max_rate: float) -> None:
        """Take new ``drive.timeout``, ``drive.cutoff_frequency``, ``drive.max_rate`` values."""
        self.timeout = timeout
        self.estimator.cutoff_frequency = cutoff_frequency
        self.estimator.max_gap_ns = timeout * 1e9
        self.gate.max_rate = max_rate

    def offer(self, stamp_ns: int, names: Sequence[str], positions: Sequence[float],
              velocities: Sequence[float], receipt_ns: int) -> Any:
        """Judge one message received at ``receipt_ns`` (node clock) and solve it if accepted."""
        verdict = self.gate.offer(stamp_ns, names, positions, velocities)
        sample = verdict.sample
        if sample is None:
            return self.result(None, verdict)
        self.last_receipt_ns = receipt_ns
        return self.result(self._solve(stamp_ns, sample), verdict)

    def _solve(self, stamp_ns: int, sample: Sample) -> Any:
        """Return the mechanism's input at an accepted ``sample`` (the drive's own part)."""
        raise NotImplementedError

    def age(self, now_ns: int) -> InputAge:
        """Age and diagnostics level of the last accepted input at ``now_ns`` (node clock)."""
        return input_age(now_ns, self.last_receipt_ns, self.start_ns, self.timeout)

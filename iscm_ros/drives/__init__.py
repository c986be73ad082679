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

"""Driven inputs, pure and ROS-free: sine drive, sample gate, rate estimator, timeout, drives."""

from iscm_ros.drives.corner_drive import CornerDrive, CornerDriveResult, CornerInput
from iscm_ros.drives.crank_drive import CrankDrive, CrankInput, DriveResult
from iscm_ros.drives.estimator import Estimate, RateEstimator, smoothing_factor
from iscm_ros.drives.followed_joint import FollowedJoint
from iscm_ros.drives.oscillate import sine_motion, sine_motion_at_phase, sine_motions
from iscm_ros.drives.sample_gate import Refusal, Sample, SampleGate, Verdict, WarningThrottle
from iscm_ros.drives.timeout import ERROR_TIMEOUT_FACTOR, input_age, InputAge, Level

__all__ = [
    'CornerDrive', 'CornerDriveResult', 'CornerInput', 'CrankDrive', 'CrankInput',
    'DriveResult', 'ERROR_TIMEOUT_FACTOR', 'Estimate', 'FollowedJoint', 'input_age',
    'InputAge', 'Level', 'RateEstimator', 'Refusal', 'Sample',
    'SampleGate', 'sine_motion', 'sine_motion_at_phase', 'sine_motions', 'smoothing_factor',
    'Verdict', 'WarningThrottle',
]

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
The MacPherson strut corner as an ISCM, pure and ROS-free: hardpoints in, kinematics out.

Its ROS parameters (hardpoints, travel, shaker; reading config/macpherson.yaml) are
:mod:`iscm_ros.parameters.corner`'s.
"""

from iscm_ros.suspension.corner import (CornerPoints, CornerState, FAR_DISTANCE,
                                        MacPhersonCorner, STATE_FIELDS)
from iscm_ros.suspension.hardpoints import (HARDPOINT_NAMES, Hardpoints, SuspensionError,
                                            Travel)

__all__ = [
    'CornerPoints', 'CornerState', 'FAR_DISTANCE', 'HARDPOINT_NAMES', 'Hardpoints',
    'MacPhersonCorner', 'STATE_FIELDS', 'SuspensionError', 'Travel',
]

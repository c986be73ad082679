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
The flood of ``--soak-drive-flood``: one crank revolution a second, played by iscm-replay.

:func:`flood_recording` is the input: the crank angle over one revolution in
:data:`FLOOD_REVOLUTION_S`, sampled at the flood's rate, looped without a seam;
:func:`flood_command` plays it on ``drive_joint_states`` with
:mod:`iscm-replay <iscm_ros.tools.replay>`, every sample stamped on the flood's grid.
"""

from __future__ import annotations

import math
import sys

from iscm_ros.tools.recording import Recording
import numpy as np

#: Default input rate of the JointState flood [Hz] (issue 11: "a 10 kHz flood").
FLOOD_RATE_HZ = 10000.0
#: The flood turns the crank once a second: one revolution, looped without a seam.
FLOOD_REVOLUTION_S = 1.0


def flood_recording(rate_hz: float) -> Recording:
    """Return one crank revolution in :data:`FLOOD_REVOLUTION_S` sampled at ``rate_hz``."""
    count = max(2, round(rate_hz * FLOOD_REVOLUTION_S))
    steps = np.arange(count, dtype=np.float64)
    return Recording('crank_angle', steps / rate_hz, steps * (2.0 * math.pi / count))


def flood_command(path: str, joint: str, wait_s: float) -> list[str]:
    """Return the command of the flood: ``iscm-replay`` of ``path``, looped."""
    return [sys.executable, '-m', 'iscm_ros.tools.replay', path, '--joint', joint, '--loop',
            '--wait-subscribers', repr(wait_s)]

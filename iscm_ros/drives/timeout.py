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
Input timeout: the age of the last accepted drive sample as a diagnostics level.

OK while age <= ``drive.timeout``; WARN past it; ERROR past
:data:`ERROR_TIMEOUT_FACTOR` times it.  The age is measured on the node's own clock
(receipt time of the last accepted sample, or the start of the drive before any), not
from the header stamps, so a replayed log or a sender's clock offset cannot trip it.
Nothing is extrapolated meanwhile: the node just publishes nothing.  Pure; ROS-free.
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple, Optional

#: ERROR once the input is this many timeouts old.
ERROR_TIMEOUT_FACTOR = 3.0


class Level(IntEnum):
    """Diagnostics level; the values are diagnostic_msgs/DiagnosticStatus's bytes."""

    OK = 0
    WARN = 1
    ERROR = 2


class InputAge(NamedTuple):
    """The drive input's age [s], its level and a one-line message."""

    level: Level
    age: float
    message: str


def input_age(now_ns: int, last_input_ns: Optional[int], start_ns: int,
              timeout: float) -> InputAge:
    """
    Rate the age of the last accepted input at ``now_ns`` (all on the node's clock).

    ``last_input_ns`` is None before the first accepted sample: the age then runs from
    ``start_ns``.  ``timeout`` [s] > 0.
    """
    since = start_ns if last_input_ns is None else last_input_ns
    age = max(now_ns - since, 0) * 1e-9
    if age > ERROR_TIMEOUT_FACTOR * timeout:
        level = Level.ERROR
    elif age > timeout:
        level = Level.WARN
    else:
        level = Level.OK
    what = f'no input for {age:.3f} s since start' if last_input_ns is None \
        else f'last input {age:.3f} s ago'
    return InputAge(level, age, f'{what} (drive.timeout = {timeout!r} s)')

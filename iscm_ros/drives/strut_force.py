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
The road plant's two inputs: the strut-force command and the road height, pure.

:class:`StrutForceCommand` is what ``strut_force_command`` (N, positive extending)
becomes on the strut.  A command is

* refused when it is not finite (NaN, inf): counted, nothing of it is applied, the one
  in force stays (its age too);
* clamped to +-``ride.max_force`` (counted, applied clamped);
* held for ``ride.command_timeout`` seconds after its receipt (node clock), then
  dropped to 0 (:meth:`StrutForceCommand.timed_out`; the node's diagnostics WARN) until
  the next one;
* with ``ride.semi_active`` true, applied only when a damper could give it: opposite in
  sign to the strut velocity (dL/dt), else 0 (:func:`semi_active_force`).

The applied force is decided at the start of each plant step from the command in force
then; :attr:`StrutForceCommand.latency_ns` keeps receipt -> first applying step, in
steady-clock nanoseconds, for the diagnostics' p99.

:class:`HeldRoadHeight` is ``road.profile: topic``: the last accepted
``road_height_command`` (m, within +-``MAX_ROAD_HEIGHT``), held between samples (rate
0), 0 before the first; a non-finite or out-of-range value is refused and counted.
ROS-free.
"""

from __future__ import annotations

from collections import deque
import math
from typing import Deque, Optional

from iscm_ros.ride.params import MAX_ROAD_HEIGHT
from iscm_ros.ride.road import Road

#: Receipt -> applied latencies kept for the p99 (the last this many commands).
LATENCY_WINDOW = 2000


def semi_active_force(command: float, strut_velocity: float) -> float:
    """Return ``command`` if a damper could give it at ``strut_velocity`` [m/s], else 0."""
    return command if command * strut_velocity < 0.0 else 0.0


class StrutForceCommand:
    """The command in force, its age, and the counts of what was refused and clamped."""

    def __init__(self, timeout: float, max_force: float, semi_active: bool) -> None:
        self.timeout, self.max_force, self.semi_active = timeout, max_force, semi_active
        self.command = 0.0
        """The command in force [N] (after clamping), 0 before the first."""
        self.received_ns: Optional[int] = None
        """Node-clock receipt time of the command in force; None before the first."""
        self.accepted = self.refused = self.clamped = 0
        self.last_refused: Optional[float] = None
        self.latency_ns: Deque[int] = deque(maxlen=LATENCY_WINDOW)
        self._pending_ns: Optional[int] = None

    def set_limits(self, timeout: float, max_force: float, semi_active: bool) -> None:
        """Take new ``ride.*`` values; the command in force is clamped again on use."""
        self.timeout, self.max_force, self.semi_active = timeout, max_force, semi_active

    def offer(self, value: float, receipt_ns: int, steady_ns: int = 0) -> bool:
        """Take one command received at ``receipt_ns`` (node clock); False if refused."""
        if not isinstance(value, float) or not math.isfinite(value):
            self.refused += 1
            self.last_refused = value
            return False
        limit = self.max_force
        if abs(value) > limit:
            self.clamped += 1
            value = math.copysign(limit, value)
        self.accepted += 1
        self.command, self.received_ns, self._pending_ns = value, receipt_ns, steady_ns
        return True

    def age(self, now_ns: int) -> Optional[float]:
        """Return the age [s] of the command in force at ``now_ns``; None before the first."""
        return None if self.received_ns is None else max(now_ns - self.received_ns, 0) * 1e-9

    def timed_out(self, now_ns: int) -> bool:
        """Return True once the command in force is older than ``ride.command_timeout``."""
        age = self.age(now_ns)
        return age is not None and age > self.timeout

    def force(self, now_ns: int, strut_velocity: float, steady_ns: int = 0) -> float:
        """Return the force [N] to apply over a step starting now (node clock ``now_ns``)."""
        if self._pending_ns is not None:
            self.latency_ns.append(max(steady_ns - self._pending_ns, 0))
            self._pending_ns = None
        if self.received_ns is None or self.timed_out(now_ns):
            return 0.0
        command = max(-self.max_force, min(self.max_force, self.command))
        return semi_active_force(command, strut_velocity) if self.semi_active else command

    def latency_p99(self) -> float:
        """Return the p99 of receipt -> applied [s] over the last commands (nan if none)."""
        if not self.latency_ns:
            return math.nan
        ordered = sorted(self.latency_ns)
        return ordered[min(len(ordered) - 1, int(math.ceil(0.99 * len(ordered))) - 1)] * 1e-9


class HeldRoadHeight(Road):
    """``road.profile: topic``: the last accepted road height, held (rate 0)."""

    def __init__(self) -> None:
        self.value = 0.0
        self.accepted = self.refused = 0
        self.last_refused: Optional[float] = None

    def offer(self, value: float) -> bool:
        """Take one ``road_height_command`` [m]; False (counted) if not finite or beyond 1 m."""
        if not isinstance(value, float) or not math.isfinite(value) \
                or abs(value) > MAX_ROAD_HEIGHT:
            self.refused += 1
            self.last_refused = value
            return False
        self.accepted += 1
        self.value = value
        return True

    def height(self, time: float) -> float:
        """Return the held height."""
        return self.value

    def rate(self, time: float) -> float:
        """Return 0 (held)."""
        return 0.0


def skyhook_force(gain: float, body_velocity: float, strut_velocity: float,
                  semi_active: bool) -> float:
    """
    Return the skyhook strut force [N]: -``gain`` body_velocity (positive extending).

    ``semi_active``: only what a damper could give at ``strut_velocity`` (else 0).
    """
    force = -gain * body_velocity
    return semi_active_force(force, strut_velocity) if semi_active else force

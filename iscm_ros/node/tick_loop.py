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
Tick timers run by the process's own spin loop instead of rclpy timers.

Under rclpy's EventsExecutor a timer tick is a wake of the executor's timer thread, an
event queued and a second wake of the spinning thread; iscm-bench measured that hand-over
at about a fifth of a 1 kHz node's CPU (docs/performance.md).  A :class:`TickLoop`
timer costs one wake: :func:`~iscm_ros.node.runtime.spin_until_shutdown` waits in
``executor.spin_once`` only until the next deadline, then calls the tick itself.

Deadlines are on CLOCK_MONOTONIC, so a step of the system clock neither stalls nor
bursts the ticks (the node still stamps with its own clock); a tick late by more than a
period skips the missed ones and keeps the phase, as an rcl timer does.  Nodes use this
only for wall-clock ticks under :func:`~iscm_ros.node.runtime.run`: under sim time, or
in another process's executor, they keep an rclpy timer, which follows /clock and
needs no cooperating loop.
"""

from __future__ import annotations

import time
from typing import Callable, Optional


class LoopTimer:
    """One periodic callback of a :class:`TickLoop`; :meth:`TickLoop.destroy_timer` ends it."""

    def __init__(self, period_s: float, callback: Callable[[], None], now_ns: int) -> None:
        if not period_s > 0.0:
            raise ValueError(f'timer period {period_s!r} s: must be > 0')
        self.period_ns = max(1, round(period_s * 1e9))
        self.callback = callback
        #: The next deadline [ns, CLOCK_MONOTONIC].
        self.due_ns = now_ns + self.period_ns
        #: While the callback runs: how late [ns] it was called after the last deadline
        #: passed (0 ... period), so a tick can tell the time it was due at.
        self.late_ns = 0
        #: While the callback runs: that deadline [ns, CLOCK_MONOTONIC].  A callback reads
        #: its lateness against it next to its own clock reading (:meth:`TickLoop.now_ns`),
        #: so a stall between the loop's reading and the callback's does not shift it.
        self.deadline_ns = self.due_ns

    def fire_if_due(self, now_ns: int) -> bool:
        """Run the callback when its deadline has passed; True if it ran."""
        late_ns = now_ns - self.due_ns
        if late_ns < 0:
            return False
        # Next deadline on the period grid after now: late by k periods skips k ticks.
        self.due_ns += (late_ns // self.period_ns + 1) * self.period_ns
        self.late_ns = late_ns % self.period_ns
        self.deadline_ns = now_ns - self.late_ns
        self.callback()
        return True


class TickLoop:
    """The timers a spin loop runs between two ``spin_once`` calls."""

    def __init__(self, clock_ns: Callable[[], int] = time.monotonic_ns) -> None:
        self._clock_ns = clock_ns
        self._timers: list[LoopTimer] = []

    def now_ns(self) -> int:
        """Return the loop's clock [ns, CLOCK_MONOTONIC unless another was given]."""
        return self._clock_ns()

    @property
    def timers(self) -> tuple[LoopTimer, ...]:
        """Return the running timers."""
        return tuple(self._timers)

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> LoopTimer:
        """Call ``callback`` every ``period_s`` seconds from now on (first call one period on)."""
        timer = LoopTimer(period_s, callback, self._clock_ns())
        self._timers.append(timer)
        return timer

    def destroy_timer(self, timer: LoopTimer) -> None:
        """Stop ``timer`` (idempotent)."""
        if timer in self._timers:
            self._timers.remove(timer)

    def run_due(self) -> Optional[float]:
        """Run every timer whose deadline has passed; return the seconds to the next one."""
        for timer in list(self._timers):  # a callback may destroy or create timers
            if timer in self._timers:
                timer.fire_if_due(self._clock_ns())
        if not self._timers:
            return None
        return max(0.0, (min(t.due_ns for t in self._timers) - self._clock_ns()) * 1e-9)

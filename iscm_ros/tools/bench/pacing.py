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
The bench's paced loop: one tick a period on a ``time.monotonic`` deadline, as a timer does.

:func:`paced` is the loop of the Python floor publisher and of the bench's feeds (the
drive section's joint-state feed, the ride section's force feed).  A tick late by more
than a period restarts the deadline (the late ticks are skipped, as a timer and
``floor.c`` do) instead of firing a burst to catch up.
"""

from __future__ import annotations

import time
from typing import Callable, Iterator


def paced(period: float, running: Callable[[], bool]) -> Iterator[None]:
    """Yield once every ``period`` [s] while ``running()`` is true."""
    deadline = time.monotonic()
    while running():
        deadline += period
        delay = deadline - time.monotonic()
        if delay > 0.0:
            time.sleep(delay)
        elif delay < -period:
            deadline = time.monotonic()  # late by more than a period: skip
        yield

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

"""CPU time from /proc (a process, the whole machine) and a description of the machine."""

from __future__ import annotations

import os
import sys
from typing import Any


def process_cpu_seconds(pid: int) -> float:
    """Return utime + stime of process ``pid`` (all threads) [s]."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def machine_busy_seconds() -> float:
    """Return the CPU seconds all processes of the machine spent busy so far (/proc/stat)."""
    with open('/proc/stat', encoding='ascii') as stream:
        fields = [int(v) for v in stream.readline().split()[1:]]
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    # guest time is already counted in user: leave it out of the sum.
    return (sum(fields[:8]) - idle) / os.sysconf('SC_CLK_TCK')


def machine_info() -> dict[str, Any]:
    """Describe this machine: CPU count, CPU model, Python and RMW."""
    model = 'unknown'
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as stream:
            for line in stream:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:
        cpus = os.cpu_count() or 0
    try:
        from rclpy.utilities import get_rmw_implementation_identifier
        rmw = get_rmw_implementation_identifier()
    except Exception:
        rmw = 'unknown'
    return {'nproc': cpus, 'cpu_model': model, 'python': sys.version.split()[0], 'rmw': rmw}

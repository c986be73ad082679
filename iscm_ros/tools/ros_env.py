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
Process set-up shared by iscm-bench and the test harness: executable, isolated domain.

Every node run gets its own random ``ROS_DOMAIN_ID`` with localhost-only discovery, so
runs never see each other nor anything off this machine.
"""

from __future__ import annotations

import os
import random
import shutil
import sys
from typing import Optional, Sequence


def find_node_executable() -> Optional[str]:
    """Return the installed ``iscm_node`` (ISCM_NODE_EXECUTABLE, PATH, next to python)."""
    explicit = os.environ.get('ISCM_NODE_EXECUTABLE')
    if explicit:
        return explicit
    return shutil.which('iscm_node') or shutil.which(
        'iscm_node', path=os.path.dirname(sys.executable))


def random_domain_id(avoid: Sequence[int] = ()) -> int:
    """Pick a domain id from the range ROS 2 allows on Linux, not one in ``avoid``."""
    chooser = random.SystemRandom()
    while True:
        domain = chooser.randint(1, 101)
        if domain not in avoid:
            return domain


def isolated_environment(domain_id: int) -> dict[str, str]:
    """Return this process's environment on its own localhost-only domain, unbuffered."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    return env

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

"""Test-wide settings and fixtures: Hypothesis derandomised in CI; a DDS domain per test."""

import os

from hypothesis import settings
from iscm_ros.tools.ros_env import random_domain_id
import pytest

# Locally every run explores new examples; in CI (CI=true) the examples are fixed so that
# the same commit always tests the same cases.
settings.register_profile('ci', derandomize=True, print_blob=True)
if os.environ.get('CI'):
    settings.load_profile('ci')


def pytest_collection_modifyitems(config, items):
    """Leave out the ``long`` tests unless the -m expression names them (``-m long``)."""
    if 'long' in (config.getoption('markexpr') or ''):
        return
    kept = [item for item in items if item.get_closest_marker('long') is None]
    if len(kept) < len(items):
        config.hook.pytest_deselected(items=[i for i in items if i.get_closest_marker('long')])
        items[:] = kept


@pytest.fixture
def domain() -> int:
    """Return a random ROS_DOMAIN_ID for one test (ros_harness isolates it to localhost)."""
    return random_domain_id()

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
Test-wide settings and fixtures.

- ``test/support/`` (the shared harnesses and helpers) is importable by its module names.
- Hypothesis is derandomised in CI (CI=true).
- ``domain``: a random ROS_DOMAIN_ID of this worker's share (see helpers.worker_domain_ids).
- Tests marked ``long`` (soaks, long signal sweeps) run on demand only: with ``--long``,
  ``ISCM_LONG=1`` or ``-m long``; otherwise they are deselected.
"""

import os
import sys

from hypothesis import settings
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), 'support'))

from helpers import random_domain_id  # noqa: E402, I100 - importable once support/ is on the path

# Locally every run explores new examples; in CI (CI=true) the examples are fixed so that
# the same commit always tests the same cases.
settings.register_profile('ci', derandomize=True, print_blob=True)
if os.environ.get('CI'):
    settings.load_profile('ci')


def pytest_addoption(parser: pytest.Parser) -> None:
    """Add ``--long``: run the on-demand tests (marked ``long``) too."""
    parser.addoption('--long', action='store_true', default=False,
                     help='also run the on-demand long tests (marked long; or ISCM_LONG=1)')


def long_tests_wanted(config: pytest.Config) -> bool:
    """Whether this run includes the ``long`` tests (--long, ISCM_LONG=1 or ``-m`` naming it)."""
    return (config.getoption('--long') or os.environ.get('ISCM_LONG', '') == '1'
            or 'long' in (config.getoption('markexpr') or ''))


def pytest_collection_modifyitems(config: pytest.Config, items: list) -> None:
    """Leave out (deselect) the ``long`` tests unless they are asked for."""
    if long_tests_wanted(config):
        return
    kept = [item for item in items if item.get_closest_marker('long') is None]
    if len(kept) < len(items):
        config.hook.pytest_deselected(items=[i for i in items if i.get_closest_marker('long')])
        items[:] = kept


@pytest.fixture
def domain() -> int:
    """Return a random ROS_DOMAIN_ID for one test (ros_harness isolates it to localhost)."""
    return random_domain_id()

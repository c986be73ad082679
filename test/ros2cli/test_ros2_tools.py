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
The package through the real ``ros2`` tools, as a user starts it (test/ros2_cli.py).

``ros2 launch`` of every launch file with its documented arguments: the topics appear in
their namespaces at their rate (judged from the stamps), Ctrl-C ends every process
"finished cleanly".  ``ros2 run`` of every executable, ``ros2 pkg executables``,
``ros2 interface show``, ``ros2 topic echo/hz``, ``ros2 param get/set/dump/load`` (a bad set
refused with the rule) and ``ros2 lifecycle get/set/nodes`` through every transition.
Skipped, saying why, on a machine without the ros2 CLI sources; failed in CI instead.
Each ``ros2`` call runs without the daemon (``--no-daemon``: a daemon outlives the test and
its domain) and spins 1 s for discovery; a call that found no node did nothing and is
repeated (:func:`ros2_cases.ros2_found`), and the service calls wait for their service
themselves.
"""

import os
import sys

from iscm_ros.tools.ros_env import random_domain_id
import pytest
from ros2_cases import (check_launch, check_lifecycle, check_node_run, check_param,
                        check_pkg_executables_and_interfaces, check_tool_help,
                        check_topic_hz, launch_cases, NODES, TOOLS)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: Where the pip install put config/ (the venv is the ament prefix).
CONFIG = os.path.join(sys.prefix, 'share', 'iscm_ros', 'config')
LAUNCHES = launch_cases(CONFIG)


def test_every_launch_file_is_launched():
    files = {name for name in os.listdir(os.path.join(REPO, 'launch'))
             if name.endswith('.launch.py')}
    assert files == {arguments[0] for arguments, _, _ in LAUNCHES.values()}


@pytest.mark.parametrize('case', sorted(LAUNCHES))
def test_ros2_launch_of_every_launch_file(case):
    check_launch(random_domain_id(), case, CONFIG)


def test_managed_false_autostart_leaves_it_unconfigured_for_ros2_lifecycle():
    check_lifecycle(random_domain_id())


def test_ros2_param_get_set_dump_load_and_a_refused_set(tmp_path):
    check_param(random_domain_id(), CONFIG, tmp_path)


def test_ros2_topic_hz_of_a_node_started_by_ros2_run():
    check_topic_hz(random_domain_id(), CONFIG)


@pytest.mark.parametrize('tool', TOOLS)
def test_ros2_run_of_every_tool(tool):
    check_tool_help(random_domain_id(), tool)


@pytest.mark.parametrize('executable', NODES)
def test_ros2_run_of_every_node(executable):
    check_node_run(random_domain_id(), executable, CONFIG)


def test_ros2_pkg_executables_and_interface_show():
    check_pkg_executables_and_interfaces(random_domain_id())

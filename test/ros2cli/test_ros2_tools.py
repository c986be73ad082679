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
repeated (:func:`_ros2`), and the service calls wait for their service themselves.
"""

import os
import re
import sys
import time

from iscm_ros.tools.ros_env import random_domain_id
import pytest
from ros2_cases import (assert_at_rate, check_launch, check_node_run, check_tool_help,
                        EXECUTABLES, launch_cases, NODES, TOOLS)
from ros2_cli import assert_clean_exit, Ros2Process, run_ros2
from ros_harness import Listener
from sensor_msgs.msg import JointState

pytestmark = [pytest.mark.ros, pytest.mark.slow]

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: Where the pip install put config/ (the venv is the ament prefix).
CONFIG = os.path.join(sys.prefix, 'share', 'iscm_ros', 'config')
LAUNCHES = launch_cases(CONFIG)


#: What a ros2 verb says when its spin discovered neither the node nor the topic.
UNDISCOVERED = ('Node not found', 'Could not determine the type for the passed topic')


def _ros2(domain, *args, timeout=40.0):
    """
    Run ``ros2 ARGS`` until it finds its node or topic (until discovery it says so).

    Without the daemon each call discovers the graph anew: on a loaded host a 1 s spin is
    not always enough.  Only those answers are retried: nothing was done then.
    """
    deadline = time.monotonic() + timeout
    while True:
        result = run_ros2(domain, list(args))
        if not any(words in result.stderr for words in UNDISCOVERED) \
                or time.monotonic() > deadline:
            return result
        time.sleep(0.5)


def test_every_launch_file_is_launched():
    files = {name for name in os.listdir(os.path.join(REPO, 'launch'))
             if name.endswith('.launch.py')}
    assert files == {arguments[0] for arguments, _, _ in LAUNCHES.values()}


@pytest.mark.parametrize('case', sorted(LAUNCHES))
def test_ros2_launch_of_every_launch_file(case):
    check_launch(random_domain_id(), case, CONFIG)


def test_managed_false_autostart_leaves_it_unconfigured_for_ros2_lifecycle():
    domain = random_domain_id()
    node = '/rig/iscm_node'
    with Listener(domain) as listener:
        listener.subscribe('/rig/joint_states', JointState)
        with Ros2Process(domain, ['launch', 'iscm_ros', 'iscm.launch.py', 'namespace:=rig',
                                  'managed:=true', 'autostart:=false']) as launch:
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline:
                nodes = run_ros2(domain, ['lifecycle', 'nodes', '--no-daemon', '--spin-time',
                                          '1'])
                if node in nodes.stdout.split():
                    break
                time.sleep(0.5)
            assert node in nodes.stdout.split(), nodes.stdout + nodes.stderr

            def state():
                result = _ros2(domain, 'lifecycle', 'get', '--no-daemon', '--spin-time', '1', node)
                return result.stdout.split(' [')[0].strip()

            assert state() == 'unconfigured'
            time.sleep(1.0)
            assert listener.received('/rig/joint_states') == []  # autostart:=false
            for transition, expected in (('configure', 'inactive'), ('activate', 'active'),
                                         ('deactivate', 'inactive'),
                                         ('cleanup', 'unconfigured')):
                result = _ros2(domain, 'lifecycle', 'set', '--no-daemon', '--spin-time', '1',
                               node, transition)
                assert 'Transitioning successful' in result.stdout, result.stdout + result.stderr
                assert state() == expected
                if expected == 'active':
                    assert_at_rate(listener, '/rig/joint_states', 100.0, count=30)
            result = _ros2(domain, 'lifecycle', 'set', '--no-daemon', '--spin-time', '1', node,
                           'shutdown')
            assert 'Transitioning successful' in result.stdout, result.stdout + result.stderr
            assert state() == 'finalized'
            assert_clean_exit(launch)


def test_ros2_param_get_set_dump_load_and_a_refused_set(tmp_path):
    domain = random_domain_id()
    node = '/rig/iscm_node'
    with Ros2Process(domain, ['run', 'iscm_ros', 'iscm_node', '--ros-args',
                              '-r', '__ns:=/rig', '--params-file',
                              f'{REPO}/config/iscm.yaml']) as run:
        got = _ros2(domain, 'param', 'get', '--no-daemon', '--spin-time', '1', node,
                    'publish_rate')
        assert got.stdout.strip() == 'Double value is: 100.0', got.stdout + got.stderr
        refused = _ros2(domain, 'param', 'set', '--no-daemon', '--spin-time', '1', node,
                        'publish_rate', '-5.0')
        # Refused by the range its descriptor declares, the rule in the answer.
        refusal = refused.stdout + refused.stderr
        assert 'Setting parameter failed' in refusal and 'publish_rate' in refusal
        assert '-5.0' in refusal and 'Min: 0.0' in refusal, refusal
        done = _ros2(domain, 'param', 'set', '--no-daemon', '--spin-time', '1', node,
                     'publish_rate', '50.0')
        assert done.stdout.strip() == 'Set parameter successful', done.stdout + done.stderr
        dump = _ros2(domain, 'param', 'dump', '--no-daemon', '--spin-time', '1', node)
        assert 'publish_rate: 50.0' in dump.stdout, dump.stdout
        dumped = tmp_path / 'dump.yaml'
        dumped.write_text(dump.stdout.replace('publish_rate: 50.0', 'publish_rate: 80.0'),
                          encoding='utf-8')
        load = _ros2(domain, 'param', 'load', '--no-daemon', '--spin-time', '1', node,
                     str(dumped))
        assert 'Set parameter publish_rate successful' in load.stdout, load.stdout + load.stderr
        got = _ros2(domain, 'param', 'get', '--no-daemon', '--spin-time', '1', node,
                    'publish_rate')
        assert got.stdout.strip() == 'Double value is: 80.0'
        echo = _ros2(domain, 'topic', 'echo', '--no-daemon', '--spin-time', '1', '--once',
                     '/rig/joint_states')
        assert 'crank_joint' in echo.stdout and 'position:' in echo.stdout, echo.stderr
        status, _ = run.interrupt()
        assert status == 0, run.output[-2000:]


def test_ros2_topic_hz_of_a_node_started_by_ros2_run():
    domain = random_domain_id()
    with Ros2Process(domain, ['run', 'iscm_ros', 'macpherson_node', '--ros-args',
                              '--params-file', f'{REPO}/config/macpherson.yaml']) as run:
        with Ros2Process(domain, ['topic', 'hz', '/strut_length', '--window', '100']) as hz:
            time.sleep(8.0)
            hz.interrupt()
        rates = [float(rate) for rate in re.findall(r'average rate: ([0-9.]+)', hz.output)]
        assert rates and rates[-1] == pytest.approx(100.0, rel=0.1), hz.output
        status, _ = run.interrupt()
        assert status == 0, run.output[-2000:]


@pytest.mark.parametrize('tool', TOOLS)
def test_ros2_run_of_every_tool(tool):
    check_tool_help(random_domain_id(), tool)


@pytest.mark.parametrize('executable', NODES)
def test_ros2_run_of_every_node(executable):
    check_node_run(random_domain_id(), executable, CONFIG)


def test_ros2_pkg_executables_and_interface_show():
    domain = random_domain_id()
    listed = run_ros2(domain, ['pkg', 'executables', 'iscm_ros'])
    assert listed.stdout.split() == [word for name in EXECUTABLES
                                     for word in ('iscm_ros', name)]
    for interface, field in (('sensor_msgs/msg/JointState', 'float64[] position'),
                             ('std_msgs/msg/Float64', 'float64 data'),
                             ('visualization_msgs/msg/MarkerArray', 'Marker[] markers'),
                             ('diagnostic_msgs/msg/DiagnosticArray', 'DiagnosticStatus[]')):
        shown = run_ros2(domain, ['interface', 'show', interface])
        assert shown.returncode == 0 and field in shown.stdout, interface

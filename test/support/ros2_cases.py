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
What a user does with the ``ros2`` tools, and how each is judged.

``ros2 launch`` of every launch file, ``ros2 run`` of every executable, ``ros2 lifecycle``
through every transition, ``ros2 param get/set/dump/load`` (a bad set refused with the
rule), ``ros2 topic echo/hz``, ``ros2 pkg executables`` and ``ros2 interface show``.

Shared by the two install routes (test/ros2cli/): the pip install (the venv is the ament
prefix) and a colcon build of the workspace (its ``install/setup.bash`` sourced).  Each
check takes the route's environment and working directory; ``config`` is the folder the
route installed ``config/`` to.
"""

import os
from pathlib import Path
import re
import subprocess
import time
from typing import Callable, Optional, Sequence

from iscm_ros.entry_points import EXECUTABLES as ENTRY_POINTS
from iscm_ros.interface import STRUT_FORCE_COMMAND_TOPIC
import numpy as np
import pytest
from ros2_cli import assert_clean_exit, Ros2Process, run_ros2
from ros_harness import Listener, stamp_ns
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: Every installed executable, as ``ros2 pkg executables`` lists them (sorted).
EXECUTABLES = tuple(sorted(ENTRY_POINTS))
#: The executables that are ROS nodes (parameters by --ros-args, no --help of their own).
NODES = ('iscm_node', 'iscm-skyhook', 'macpherson_node')
#: The command-line tools: each answers ``--help`` with its usage.
TOOLS = tuple(name for name in EXECUTABLES if name not in NODES)


def launch_cases(config: str) -> dict[str, tuple[list[str], list[str], list[str]]]:
    """
    Return {case: (ros2 launch arguments, JointState topics, Float64 topics)}.

    Every launch file with its documented arguments: namespace, parameter file,
    managed, the mirrored axle, the four corners, the replay, the ride with its controller.
    """
    return {
        'iscm namespace': (['iscm.launch.py', 'namespace:=rig', 'log_level:=warn'],
                           ['/rig/joint_states'], ['/rig/coupler_length']),
        'iscm params_file managed': (
            ['iscm.launch.py', f'params_file:={config}/iscm.yaml', 'managed:=true'],
            ['/joint_states'], ['/slider_angle']),
        'macpherson namespace managed': (
            ['macpherson.launch.py', 'namespace:=corner', 'managed:=true'],
            ['/corner/joint_states'], ['/corner/strut_length', '/corner/camber_angle']),
        'front axle mirrored': (
            ['front_axle.launch.py', 'namespace:=car'],
            ['/car/front_left/joint_states', '/car/front_right/joint_states'],
            ['/car/front_left/half_track', '/car/front_right/half_track']),
        'four corners': (['four_corners.launch.py', 'namespace:=car'],
                         [f'/car/{corner}/joint_states' for corner in
                          ('front_left', 'front_right', 'rear_left', 'rear_right')], []),
        'replay': (['replay.launch.py', 'namespace:=rig', 'rate_scale:=1.0'],
                   ['/rig/drive_joint_states'], ['/rig/strut_length']),
        # The plant closed by iscm-skyhook: its command proves the controller runs.
        'ride skyhook': (['ride.launch.py', 'namespace:=car', 'controller:=skyhook',
                          'publish_rate:=100.0'],
                         ['/car/joint_states'],
                         ['/car/body_velocity', f'/car/{STRUT_FORCE_COMMAND_TOPIC}']),
    }


def assert_at_rate(listener: Listener, topic: str, rate_hz: float, count: int = 60,
                   timeout: float = 30.0) -> None:
    """
    Wait for ``count`` JointStates on ``topic`` after a warm-up; check their stamps' spacing.

    The median spacing within [0.9, 1.9) periods: a loaded 2-core host ticks late, never
    early (four nodes beside other suites at load 25: 16.3 ms seen for 10 ms); half the
    rate or less, or a faster one, is outside.
    """
    assert listener.wait_for_messages(topic, 10, timeout), f'{topic}: nothing'
    listener.clear()
    messages = listener.wait_for_messages(topic, count, timeout)
    assert len(messages) >= count, f'{topic}: {len(messages)} messages'
    spacing = np.median(np.diff([stamp_ns(m) for m in messages])) * 1e-9
    assert 0.9 / rate_hz <= spacing < 1.9 / rate_hz, (topic, spacing)


def check_launch(domain: int, case: str, config: str, env: Optional[dict] = None,
                 cwd: Optional[str] = None,
                 started: Optional[Callable[[Ros2Process], None]] = None) -> None:
    """
    ``ros2 launch iscm_ros`` the ``case``: its topics at their rate, then Ctrl-C, all clean.

    ``started(launch)``, when given, is called once the topics flow (the route's own check).
    """
    arguments, joint_topics, float_topics = launch_cases(config)[case]
    with Listener(domain) as listener:
        for topic in joint_topics:
            listener.subscribe(topic, JointState)
        for topic in float_topics:
            listener.subscribe(topic, Float64)
        with Ros2Process(domain, ['launch', 'iscm_ros', *arguments], env=env,
                         cwd=cwd) as launch:
            # The replay publishes at 200 Hz (its recording's rate), the nodes at 100 Hz.
            for topic in joint_topics:
                assert_at_rate(listener, topic, 200.0 if case == 'replay' else 100.0)
            for topic in float_topics:
                assert listener.wait_for_messages(topic, 20), topic
            if case == 'front axle mirrored':
                left = listener.received('/car/front_left/half_track')[-1].data
                right = listener.received('/car/front_right/half_track')[-1].data
                # Mirrored: the right corner's half track is the left's magnitude (> 0 both).
                assert left > 0.0 and right > 0.0
            if started is not None:
                started(launch)
            assert_clean_exit(launch)
    assert 'Traceback' not in launch.output, launch.output[-3000:]


def check_tool_help(domain: int, tool: str, env: Optional[dict] = None) -> None:
    """``ros2 run iscm_ros TOOL --help``: exit 0, its usage on stdout."""
    result = run_ros2(domain, ['run', 'iscm_ros', tool, '--help'], env=env)
    assert result.returncode == 0, (tool, result.stderr)
    assert result.stdout.startswith('usage: '), (tool, result.stdout)


def _node_arguments(executable: str, config: str) -> Sequence[str]:
    files = {'iscm_node': 'iscm.yaml', 'macpherson_node': 'macpherson.yaml'}
    if executable not in files:
        return []
    return ['--ros-args', '--params-file', os.path.join(config, files[executable])]


def _answered(listener: Listener, executable: str) -> bool:
    """Whether the node answered: a state published, or the skyhook's command."""
    if executable == 'iscm-skyhook':  # -gain v, v = 0.1 m/s, the default gain 2000 N s/m
        commands = listener.received(f'/{STRUT_FORCE_COMMAND_TOPIC}')
        return any(m.data == -2000.0 * 0.1 for m in commands)
    return len(listener.received('/joint_states')) >= 20


def check_node_run(domain: int, executable: str, config: str, env: Optional[dict] = None,
                   cwd: Optional[str] = None,
                   started: Optional[Callable[[Ros2Process], None]] = None) -> None:
    """
    ``ros2 run iscm_ros NODE`` (its installed parameter file): it works, Ctrl-C ends it, 0.

    A state node publishes joint_states; iscm-skyhook answers a body_velocity (sent again
    every 0.25 s: its input is best effort) with its command.
    """
    with Listener(domain) as listener:
        listener.subscribe('/joint_states', JointState)
        listener.subscribe(f'/{STRUT_FORCE_COMMAND_TOPIC}', Float64)
        body = listener.node.create_publisher(Float64, '/body_velocity', 10)
        with Ros2Process(domain, ['run', 'iscm_ros', executable,
                                  *_node_arguments(executable, config)],
                         env=env, cwd=cwd) as run:
            deadline = time.monotonic() + 30.0
            while not _answered(listener, executable) and time.monotonic() < deadline:
                if executable == 'iscm-skyhook':
                    body.publish(Float64(data=0.1))
                listener.wait_for(lambda: _answered(listener, executable), 0.25)
            assert _answered(listener, executable), executable
            if started is not None:
                started(run)
            status, _ = run.interrupt()
    assert status == 0 and 'Traceback' not in run.output, run.output[-2000:]


#: What a ros2 verb says when its spin discovered neither the node nor the topic.
UNDISCOVERED = ('Node not found', 'Could not determine the type for the passed topic')


def ros2_found(domain: int, *args: str, env: Optional[dict] = None,
               timeout: float = 40.0) -> subprocess.CompletedProcess:
    """
    Run ``ros2 ARGS`` until it finds its node or topic (until discovery it says so).

    Without the daemon each call discovers the graph anew: on a loaded host a 1 s spin is
    not always enough.  Only those answers are retried: nothing was done then.
    """
    deadline = time.monotonic() + timeout
    while True:
        result = run_ros2(domain, list(args), env=env)
        if not any(words in result.stderr for words in UNDISCOVERED) \
                or time.monotonic() > deadline:
            return result
        time.sleep(0.5)


def check_lifecycle(domain: int, env: Optional[dict] = None, cwd: Optional[str] = None) -> None:
    """
    ``iscm.launch.py managed:=true autostart:=false``, then ``ros2 lifecycle`` through it all.

    ``lifecycle nodes`` lists it, ``get`` says unconfigured and nothing is published;
    configure, activate (publishing at its rate), deactivate, cleanup and shutdown each
    succeed and ``get`` reads the state they lead to; Ctrl-C then ends the launch cleanly.
    """
    node = '/rig/iscm_node'
    spin = ('--no-daemon', '--spin-time', '1')
    with Listener(domain) as listener:
        listener.subscribe('/rig/joint_states', JointState)
        with Ros2Process(domain, ['launch', 'iscm_ros', 'iscm.launch.py', 'namespace:=rig',
                                  'managed:=true', 'autostart:=false'],
                         env=env, cwd=cwd) as launch:
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline:
                nodes = run_ros2(domain, ['lifecycle', 'nodes', *spin], env=env)
                if node in nodes.stdout.split():
                    break
                time.sleep(0.5)
            assert node in nodes.stdout.split(), nodes.stdout + nodes.stderr

            def state() -> str:
                result = ros2_found(domain, 'lifecycle', 'get', *spin, node, env=env)
                return result.stdout.split(' [')[0].strip()

            assert state() == 'unconfigured'
            time.sleep(1.0)
            assert listener.received('/rig/joint_states') == []  # autostart:=false
            for transition, expected in (('configure', 'inactive'), ('activate', 'active'),
                                         ('deactivate', 'inactive'),
                                         ('cleanup', 'unconfigured'),
                                         ('shutdown', 'finalized')):
                result = ros2_found(domain, 'lifecycle', 'set', *spin, node, transition,
                                    env=env)
                assert 'Transitioning successful' in result.stdout, result.stdout + result.stderr
                assert state() == expected
                if expected == 'active':
                    assert_at_rate(listener, '/rig/joint_states', 100.0, count=30)
            assert_clean_exit(launch)


def check_param(domain: int, config: str, scratch: Path, env: Optional[dict] = None,
                cwd: Optional[str] = None) -> None:
    """
    ``ros2 param get/set/dump/load`` on a ``ros2 run`` iscm_node, and a refused set.

    The refusal comes from the range the descriptor declares, the rule in the answer;
    a dump edited and loaded back applies; ``ros2 topic echo --once`` shows a JointState.
    """
    node, spin = '/rig/iscm_node', ('--no-daemon', '--spin-time', '1')

    def ros2(*args: str) -> subprocess.CompletedProcess:
        return ros2_found(domain, *args, env=env)

    with Ros2Process(domain, ['run', 'iscm_ros', 'iscm_node', '--ros-args', '-r',
                              '__ns:=/rig', '--params-file', f'{config}/iscm.yaml'],
                     env=env, cwd=cwd) as run:
        got = ros2('param', 'get', *spin, node, 'publish_rate')
        assert got.stdout.strip() == 'Double value is: 100.0', got.stdout + got.stderr
        refused = ros2('param', 'set', *spin, node, 'publish_rate', '-5.0')
        refusal = refused.stdout + refused.stderr
        assert 'Setting parameter failed' in refusal and 'publish_rate' in refusal
        assert '-5.0' in refusal and 'Min: 0.0' in refusal, refusal
        done = ros2('param', 'set', *spin, node, 'publish_rate', '50.0')
        assert done.stdout.strip() == 'Set parameter successful', done.stdout + done.stderr
        dump = ros2('param', 'dump', *spin, node)
        assert 'publish_rate: 50.0' in dump.stdout, dump.stdout
        dumped = scratch / 'dump.yaml'
        dumped.write_text(dump.stdout.replace('publish_rate: 50.0', 'publish_rate: 80.0'),
                          encoding='utf-8')
        load = ros2('param', 'load', *spin, node, str(dumped))
        assert 'Set parameter publish_rate successful' in load.stdout, load.stdout + load.stderr
        got = ros2('param', 'get', *spin, node, 'publish_rate')
        assert got.stdout.strip() == 'Double value is: 80.0'
        echo = ros2('topic', 'echo', *spin, '--once', '/rig/joint_states')
        assert 'crank_joint' in echo.stdout and 'position:' in echo.stdout, echo.stderr
        status, _ = run.interrupt()
    assert status == 0, run.output[-2000:]


def check_topic_hz(domain: int, config: str, env: Optional[dict] = None,
                   cwd: Optional[str] = None) -> None:
    """
    ``ros2 topic hz /strut_length`` of a ``ros2 run`` macpherson_node: 100 Hz (10 %).

    ``topic hz`` of a topic not published yet only warns and ends: it starts once a
    listener has received the node's first samples.
    """
    with Listener(domain) as listener, Ros2Process(
            domain, ['run', 'iscm_ros', 'macpherson_node', '--ros-args', '--params-file',
                     f'{config}/macpherson.yaml'], env=env, cwd=cwd) as run:
        listener.subscribe('/strut_length', Float64)
        assert listener.wait_for_messages('/strut_length', 10, 60.0), run.output[-2000:]
        with Ros2Process(domain, ['topic', 'hz', '/strut_length', '--window', '100'],
                         env=env, cwd=cwd) as hz:
            time.sleep(8.0)
            hz.interrupt()
        rates = [float(rate) for rate in re.findall(r'average rate: ([0-9.]+)', hz.output)]
        assert rates and rates[-1] == pytest.approx(100.0, rel=0.1), hz.output
        status, _ = run.interrupt()
    assert status == 0, run.output[-2000:]


def check_pkg_executables_and_interfaces(domain: int, env: Optional[dict] = None) -> None:
    """``ros2 pkg executables iscm_ros`` lists every one; ``interface show`` what it publishes."""
    listed = run_ros2(domain, ['pkg', 'executables', 'iscm_ros'], env=env)
    assert listed.stdout.split() == [word for name in EXECUTABLES
                                     for word in ('iscm_ros', name)], listed.stderr
    for interface, field in (('sensor_msgs/msg/JointState', 'float64[] position'),
                             ('std_msgs/msg/Float64', 'float64 data'),
                             ('visualization_msgs/msg/MarkerArray', 'Marker[] markers'),
                             ('diagnostic_msgs/msg/DiagnosticArray', 'DiagnosticStatus[]')):
        shown = run_ros2(domain, ['interface', 'show', interface], env=env)
        assert shown.returncode == 0 and field in shown.stdout, interface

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

"""Tests of iscm-monitor: sample matching (pure) and the CLI against the real node."""

import collections
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time

from iscm_ros.interface import FLOAT_TOPICS
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.tools import monitor
import pytest
import ros_harness

pytestmark = pytest.mark.ros

MONITOR = [sys.executable, '-m', 'iscm_ros.tools.monitor']
LINE = re.compile(r'^(\w+)\s*:\s*(\S+)')


def _parse(stdout):
    """Map field -> float from ``field : value unit [...]`` lines."""
    values = {}
    for line in stdout.splitlines():
        match = LINE.match(line)
        if match and match.group(1) in monitor.UNITS:
            values[match.group(1)] = float(match.group(2))
    return values


def _joint(state, stamp_ns=5):
    return monitor.JointValues(
        stamp_ns, ('crank_joint', 'slider_joint', 'coupler_joint'),
        (state.crank_angle, state.slider_angle, state.coupler_length),
        (state.crank_velocity, state.slider_angular_velocity, state.coupler_velocity))


def _feed(tracker, state, sequence, received, skip=()):
    tracker.add_joint_state(_joint(state, stamp_ns=(sequence or 0) * 10_000_000), sequence,
                            received)
    for topic in FLOAT_TOPICS:
        if topic not in skip:
            tracker.add_float(topic, getattr(state, topic), sequence, received + 1e-4)


# --- pure -------------------------------------------------------------------------------
def test_topics_match_the_node():
    assert monitor.FLOAT_TOPICS == FLOAT_TOPICS
    assert monitor.topic_names('')['joint_states'] == '/joint_states'
    assert monitor.topic_names('/')['coupler_length'] == '/coupler_length'
    assert monitor.topic_names('a/b/')['slider_angle'] == '/a/b/slider_angle'
    assert monitor.topic_names('/ns')['joint_states'] == '/ns/joint_states'


def test_match_by_sequence_number_and_value():
    geometry = Geometry()
    tracker = monitor.MonitorState()
    assert tracker.matched_sample() is None and not tracker.anything
    states = [solve_state(geometry, 0.1 * k, 15.0) for k in range(10)]
    for k, state in enumerate(states):
        _feed(tracker, state, sequence=k + 1, received=k * 0.01,
              skip=('coupler_acceleration',) if k == 9 else ())
    sample = tracker.matched_sample()
    assert sample.matched == 'sequence' and sample.sequence == 9  # 10 lacks one topic
    expected = states[8]
    for field in monitor.FIELDS:
        assert sample.values[field] == getattr(expected, field)
    assert sample.stamp_ns == 90_000_000
    text = '\n'.join(monitor.render_sample(sample))
    assert _parse(text)['coupler_length'] == pytest.approx(expected.coupler_length, rel=1e-9)
    assert 'publication #9' in text


def test_sequence_match_rejected_when_values_disagree():
    geometry = Geometry()
    tracker = monitor.MonitorState()
    good = solve_state(geometry, 0.3, 15.0)
    _feed(tracker, good, sequence=1, received=0.0)
    other = solve_state(geometry, 1.3, 15.0)
    # A second publisher whose sequence numbers collide: values differ, so no match on #2.
    tracker.add_joint_state(_joint(other), 2, 0.01)
    for topic in FLOAT_TOPICS:
        tracker.add_float(topic, getattr(good, topic) + 1.0, 2, 0.01)
    sample = tracker.matched_sample()
    assert sample.sequence == 1
    assert sample.values['coupler_length'] == good.coupler_length


def test_match_by_value_without_sequence_numbers():
    geometry = Geometry(0.01, 0.03, 0.005, 'negative')
    tracker = monitor.MonitorState()
    states = [solve_state(geometry, 0.4 * k, 7.0, 1.0) for k in range(5)]
    for k, state in enumerate(states):
        _feed(tracker, state, sequence=None, received=k * 0.01)
    # rmw's "unsupported" value is treated like None.
    tracker.add_joint_state(_joint(states[0]), 2 ** 64 - 1, 0.05)
    sample = tracker.matched_sample()
    assert sample.matched == 'value'
    assert sample.values['crank_angle'] == states[0].crank_angle
    assert sample.values['coupler_acceleration'] == states[0].coupler_acceleration  # nearest
    tracker = monitor.MonitorState()
    for k, state in enumerate(states):
        _feed(tracker, state, sequence=None, received=k * 0.01)
    sample = tracker.matched_sample()
    for field in monitor.FIELDS:
        assert sample.values[field] == getattr(states[4], field)


def test_offset_sequence_numbers_of_a_joint_state_drive_match_by_value():
    """Velocity topics from the 2nd sample, accelerations from the 3rd: matched by value."""
    geometry = Geometry()
    tracker = monitor.MonitorState()
    states = [solve_state(geometry, 0.2 * k, 15.0, 3.0) for k in range(6)]
    counts = collections.Counter()
    for k, state in enumerate(states):
        late = {'slider_angular_velocity': 1, 'coupler_velocity': 1,
                'slider_angular_acceleration': 2, 'coupler_acceleration': 2}
        joint = _joint(state)
        if k == 0:  # the first sample of a series: no velocity yet
            joint = monitor.JointValues(joint.stamp_ns, joint.names, joint.position, ())
        tracker.add_joint_state(joint, k + 1, k * 0.001)
        for topic in FLOAT_TOPICS:
            if k >= late.get(topic, 0):
                counts[topic] += 1
                tracker.add_float(topic, getattr(state, topic), counts[topic],
                                  k * 0.001 + 1e-5)
    sample = tracker.matched_sample()
    assert sample.matched == 'value'
    for field in monitor.FIELDS:
        assert sample.values[field] == getattr(states[5], field), field


def test_view_rates_and_formatting():
    geometry = Geometry()
    tracker = monitor.MonitorState()
    for k in range(201):
        _feed(tracker, solve_state(geometry, 0.05 * k, 15.0), k + 1, received=k * 0.01)
    now = 2.0 + 0.005
    rates = [track.rate(now) for track in tracker.tracks]
    assert rates == pytest.approx([100.0] * 7, rel=0.02)
    assert tracker.joint_states.rate(now + 10.0) == 0.0
    assert tracker.joint_states.rate(2.5) < 90.0  # silence decays the rate
    lines = monitor.render_view(tracker, monitor.topic_names('ns'), now)
    assert any(line.startswith('/ns/joint_states') for line in lines)
    assert all('\x1b' not in line for line in lines)
    assert monitor.format_value('crank_angle', math.pi / 2).split('[')[1].strip() == \
        '90.0000 deg]'
    assert '[     23.4700 mm]' in monitor.format_value('coupler_length', 0.02347)
    assert monitor.format_stamp(12_000_000_345) == '12.000000345 s'
    empty = monitor.render_view(monitor.MonitorState(), monitor.topic_names(''), 0.0)
    assert any('not matched' in line for line in empty)


@pytest.mark.parametrize('argv', [['--timeout', '0'], ['--rate', '-1'], ['--bogus']])
def test_bad_arguments_exit_2(argv):
    with pytest.raises(SystemExit) as raised:
        monitor.main(argv)
    assert raised.value.code == 2


# --- against the real node --------------------------------------------------------------
def _run_monitor(domain, *argv, timeout=60.0):
    return subprocess.run(MONITOR + list(argv), env=ros_harness.ros_environment(domain),
                          cwd=ros_harness.REPO, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.slow
@pytest.mark.parametrize('values', [
    {'ground_length': 0.030, 'crank_length': 0.010, 'slider_offset': 0.005,
     'assembly_branch': 'positive'},
    {'ground_length': 0.010, 'crank_length': 0.030, 'slider_offset': 0.005,
     'assembly_branch': 'negative', 'crank_velocity': -40.0},
])
def test_once_prints_one_consistent_sample(values):
    domain = ros_harness.random_domain_id()
    namespace = f'/monitor_{os.getpid()}'
    geometry = Geometry(values['ground_length'], values['crank_length'],
                        values['slider_offset'], values['assembly_branch'])
    with ros_harness.NodeProcess(domain, namespace=namespace, parameters=values) as node:
        result = _run_monitor(domain, '--namespace', namespace.lstrip('/'), '--once',
                              '--timeout', '15')
        node.stop()
    assert result.returncode == 0, (result.stdout, result.stderr, node.stderr)
    assert '\x1b' not in result.stdout  # not a TTY: plain text
    printed = _parse(result.stdout)
    assert set(printed) == set(monitor.FIELDS), result.stdout
    assert 'values checked against joint_states' in result.stdout
    expected = solve_state(geometry, printed['crank_angle'], printed['crank_velocity'], 0.0)
    assert printed['coupler_length'] == pytest.approx(expected.coupler_length, abs=1e-9)
    assert printed['slider_angle'] == pytest.approx(expected.slider_angle, abs=1e-8)
    assert printed['coupler_velocity'] == pytest.approx(expected.coupler_velocity,
                                                        rel=1e-7, abs=1e-9)
    assert printed['coupler_acceleration'] == pytest.approx(expected.coupler_acceleration,
                                                            rel=1e-6, abs=1e-8)
    assert printed['crank_velocity'] == values.get('crank_velocity', 15.0)


@pytest.mark.slow
def test_timeout_on_an_empty_domain_exits_1():
    domain = ros_harness.random_domain_id()
    start = time.monotonic()
    result = _run_monitor(domain, '--namespace', f'nobody_{os.getpid()}', '--timeout', '2')
    elapsed = time.monotonic() - start
    assert result.returncode == 1
    assert 'no message on' in result.stderr and 'within 2 s' in result.stderr
    assert result.stderr.count('\n') == 1 and 'Traceback' not in result.stderr
    assert elapsed < 15.0
    result = _run_monitor(domain, '--namespace', f'nobody_{os.getpid()}', '--once',
                          '--timeout', '1.5')
    assert result.returncode == 1 and 'within 1.5 s' in result.stderr


@pytest.mark.slow
def test_sigint_on_the_live_view_exits_0_quickly():
    domain = ros_harness.random_domain_id()
    namespace = f'live_{os.getpid()}'
    with ros_harness.NodeProcess(domain, namespace='/' + namespace) as node:
        process = subprocess.Popen(MONITOR + ['--namespace', namespace],
                                   env=ros_harness.ros_environment(domain),
                                   cwd=ros_harness.REPO, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        try:
            lines = []

            def read():
                for line in iter(process.stdout.readline, ''):
                    lines.append(line)

            reader = threading.Thread(target=read, daemon=True)
            reader.start()
            shown = rf'/{namespace}/joint_states\s+\d+\.\d\s+[1-9]'
            deadline = time.monotonic() + 20.0
            # Wait for a refresh that shows received messages.
            while time.monotonic() < deadline and not re.search(shown, ''.join(lines)):
                time.sleep(0.05)
            seen = ''.join(lines)
            assert re.search(shown, seen), seen
            start = time.monotonic()
            process.send_signal(signal.SIGINT)
            process.wait(timeout=10.0)
            elapsed = time.monotonic() - start
            reader.join(timeout=5.0)
            stdout = ''.join(lines)
            stderr = process.stderr.read()
        finally:
            if process.poll() is None:
                process.kill()
                process.communicate()
        node.stop()
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr and 'KeyboardInterrupt' not in stderr
    assert elapsed < 2.0
    assert '\x1b' not in stdout
    # The whole output: `seen` may end in the middle of a refresh.
    assert 'coupler_length' in stdout and '[' in stdout and 'mm]' in stdout

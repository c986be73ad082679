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

"""iscm_node over real DDS: topics, rate, consistency, namespaces, sim time, parameters."""

import textwrap

from builtin_interfaces.msg import Time
from helpers import angle_difference
from iscm_ros.interface import FLOAT_TOPICS
from iscm_ros.kinematics import Geometry, solve_state
import pytest
from ros_harness import (assert_matches_kinematics, Listener, NodeProcess, set_parameters,
                         stamp_ns, stamp_seconds)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from streams import assert_in_order, assert_period, lost_ticks

pytestmark = pytest.mark.ros

DEFAULT = Geometry()


def subscribe_all(listener: Listener, namespace: str) -> None:
    listener.subscribe(f'{namespace}/joint_states', JointState)
    for topic in FLOAT_TOPICS:
        listener.subscribe(f'{namespace}/{topic}', Float64)


def test_topics_rate_stamps_and_consistency(domain):
    namespace = '/rig'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace) as node:
        subscribe_all(listener, namespace)
        listener.wait_for_messages(f'{namespace}/joint_states', 20)
        for topic in FLOAT_TOPICS:
            assert listener.wait_for_messages(f'{namespace}/{topic}', 20), topic
        listener.clear()
        assert listener.wait_for_messages(f'{namespace}/joint_states', 300, timeout=30.0)
        assert node.stop()[0] == 0
        listener.wait_for(lambda: False, 0.5)  # every stream to its last tick
        joint_states = listener.received(f'{namespace}/joint_states')
        floats = {topic: [m.data for m in listener.received(f'{namespace}/{topic}')]
                  for topic in FLOAT_TOPICS}

    assert all(m.name == ['crank_joint', 'slider_joint', 'coupler_joint']
               for m in joint_states)
    stamps = [stamp_ns(m) for m in joint_states]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    # The period from the stamps (lost and skipped ticks aside) within 10 % of
    # 1 / publish_rate = 10 ms.
    assert_period(stamps, 0.01)
    # The crank advances by omega2 * dt between stamps.
    for earlier, later in zip(joint_states, joint_states[1:]):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        advance = angle_difference(later.position[0], earlier.position[0])
        assert advance == pytest.approx(15.0 * dt, abs=1e-9)
    assert_matches_kinematics(joint_states)

    # Every Float64 stream is the same sequence of ticks as joint_states: exactly equal to
    # the JointState fields it shares, and to the kinematics (to rounding) for the rest; a
    # value may miss its JointState only where the listener lost one.
    exact = {'slider_angle': lambda m: m.position[1], 'coupler_length': lambda m: m.position[2],
             'slider_angular_velocity': lambda m: m.velocity[1],
             'coupler_velocity': lambda m: m.velocity[2]}
    lost = lost_ticks(stamps, 10_000_000)
    for topic, values in floats.items():
        if topic in exact:
            series = [exact[topic](m) for m in joint_states]
            assert_in_order(series, values, lost, 250, label=topic)
        else:
            series = [getattr(solve_state(DEFAULT, m.position[0], m.velocity[0], 0.0), topic)
                      for m in joint_states]
            assert_in_order(series, values, lost, 250, tolerance=1e-12, rel=1e-9, label=topic)


def test_remapping_and_command_line_override(domain):
    with Listener(domain) as listener, NodeProcess(
            domain, namespace='/left', remaps={'joint_states': 'strut_joints'},
            parameters={'crank_velocity': -4.0, 'joint_names': ['a', 'b', 'c']}):
        listener.subscribe('/left/strut_joints', JointState)
        messages = listener.wait_for_messages('/left/strut_joints', 30)
    assert len(messages) >= 30
    assert all(m.velocity[0] == -4.0 and m.name == ['a', 'b', 'c'] for m in messages)
    assert_matches_kinematics(messages)


@pytest.mark.parametrize('key, applies', [
    ('iscm_node', False),  # a plain key only matches the root namespace
    ('/**/iscm_node', True),
    ('/**', True),
    ('/bar/iscm_node', True),
])
def test_parameter_file_keys_in_a_namespace(domain, tmp_path, key, applies):
    params = tmp_path / 'params.yaml'
    params.write_text(textwrap.dedent(f"""\
        {key}:
          ros__parameters:
            crank_velocity: 3.0
            ground_length: 0.040
        """))
    with Listener(domain) as listener, NodeProcess(domain, params_file=str(params),
                                                   namespace='/bar'):
        listener.subscribe('/bar/joint_states', JointState)
        messages = listener.wait_for_messages('/bar/joint_states', 10)
    assert len(messages) >= 10
    geometry = Geometry(ground_length=0.040) if applies else DEFAULT
    assert all(m.velocity[0] == (3.0 if applies else 15.0) for m in messages)
    assert_matches_kinematics(messages, geometry)


def publish_clock(listener: Listener, publisher, seconds: float) -> None:
    sec = int(seconds)
    publisher.publish(Clock(clock=Time(sec=sec, nanosec=int(round((seconds - sec) * 1e9)))))


def test_sim_time_drives_the_crank_exactly(domain):
    from rclpy.qos import QoSProfile
    with Listener(domain) as listener, NodeProcess(
            domain, namespace='/sim', parameters={'use_sim_time': True}) as node:
        listener.subscribe('/sim/joint_states', JointState)
        clock = listener.node.create_publisher(Clock, '/clock', QoSProfile(depth=10))
        # No /clock yet: nothing is published.
        assert not listener.wait_for(lambda: listener.received('/sim/joint_states'), 3.0)
        start = 1000.0
        sent = []
        for step in range(400):
            now = start + 0.05 * step
            publish_clock(listener, clock, now)
            sent.append(now)
            listener.wait_for(lambda: False, 0.01)
        messages = listener.wait_for_messages('/sim/joint_states', 50)
        node.stop()
    assert 'waiting for /clock' in node.stderr + node.stdout
    assert len(messages) >= 50
    first = messages[0]
    for message in messages:
        # Stamps are the simulated times, and the crank angle is theta0 + omega*(t - t_first).
        assert stamp_seconds(message) >= start
        expected = first.position[0] + 15.0 * (stamp_ns(message) - stamp_ns(first)) * 1e-9
        assert angle_difference(message.position[0], expected) == pytest.approx(0.0, abs=1e-9)
    assert_matches_kinematics(messages)


def test_runtime_crank_velocity_change_keeps_the_angle_continuous(domain):
    with Listener(domain) as listener, NodeProcess(domain, namespace='/rt',
                                                   parameters={'publish_rate': 200.0}):
        listener.subscribe('/rt/joint_states', JointState)
        listener.wait_for_messages('/rt/joint_states', 50)
        results = set_parameters(listener, '/rt/iscm_node', {'crank_velocity': 2.0})
        assert results[0].successful, results[0].reason
        listener.wait_for(lambda: listener.received('/rt/joint_states')[-1].velocity[0] == 2.0)
        count = len(listener.received('/rt/joint_states'))
        messages = listener.wait_for_messages('/rt/joint_states', count + 50)
    velocities = [m.velocity[0] for m in messages]
    assert velocities[0] == 15.0 and velocities[-1] == 2.0
    switch = velocities.index(2.0)
    assert set(velocities[switch:]) == {2.0}
    for earlier, later in zip(messages, messages[1:]):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        advance = angle_difference(later.position[0], earlier.position[0])
        # Across the switch the advance lies between the old and the new omega * dt.
        assert 2.0 * dt - 1e-9 <= advance <= 15.0 * dt + 1e-9
    assert_matches_kinematics(messages)


def test_runtime_geometry_change_applies_at_the_next_tick(domain):
    with Listener(domain) as listener, NodeProcess(domain, namespace='/geo'):
        listener.subscribe('/geo/joint_states', JointState)
        listener.wait_for_messages('/geo/joint_states', 10)
        results = set_parameters(listener, '/geo/iscm_node', {'ground_length': 0.050})
        assert results[0].successful, results[0].reason
        listener.clear()
        messages = listener.wait_for_messages('/geo/joint_states', 20)
    assert_matches_kinematics(messages, Geometry(ground_length=0.050))


def test_zero_slider_offset_runs_and_matches_the_closed_form(domain):
    # slider_offset = 0: the coupler line passes through C (the strut axis through the
    # ball joint of a MacPherson corner), accepted since issue 10.
    geometry = Geometry(slider_offset=0.0)
    with Listener(domain) as listener:
        listener.subscribe('/zero/joint_states', JointState)
        with NodeProcess(domain, namespace='/zero', parameters={'slider_offset': 0.0}) as node:
            messages = listener.wait_for_messages('/zero/joint_states', 30)
            assert node.stop()[0] == 0, node.stderr
    assert len(messages) >= 30
    assert_matches_kinematics(messages, geometry)
    # Not the default geometry's stream: the offset really is in force.
    assert not all(m.position[1] == pytest.approx(
        solve_state(DEFAULT, m.position[0], m.velocity[0], 0.0).slider_angle, abs=1e-9)
        for m in messages)

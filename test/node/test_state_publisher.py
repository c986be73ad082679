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

"""StatePublisher with another node's fields: the same samples, pre-serialised or typed."""

from types import SimpleNamespace
from typing import NamedTuple

from iscm_ros.node import state_publisher
from iscm_ros.node.state_publisher import StatePublisher
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from ros_harness import random_domain_id
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.ros


class CornerState(NamedTuple):
    """A state of another shape than MechanismState: two joints, three Float64 topics."""

    arm_angle: float
    arm_rate: float
    strut_length: float
    strut_velocity: float
    camber_angle: float


def _state(tick: int) -> CornerState:
    return CornerState(*(tick + k / 10 for k in range(5)))


def _publish_and_receive(serialised: bool, monkeypatch) -> tuple[bool, list, dict]:
    if not serialised:
        monkeypatch.setattr(state_publisher, 'packers_agree', lambda pack, names: False)
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        talker = rclpy.create_node('talker', context=context)
        publisher = StatePublisher(
            talker, CornerState._fields, ['arm_joint', 'strut_joint'],
            ['arm_angle', 'strut_length'], ['arm_rate', 'strut_velocity'],
            ['strut_length', 'strut_velocity', 'camber_angle'], joint_states_topic='corner')
        listener = rclpy.create_node('listener', context=context)
        joint_states = []
        floats = {'strut_length': [], 'strut_velocity': [], 'camber_angle': []}
        listener.create_subscription(JointState, 'corner', joint_states.append, 100)
        for topic, values in floats.items():
            listener.create_subscription(Float64, topic,
                                         lambda m, values=values: values.append(m.data), 100)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(listener)
        for _ in range(100):  # until the listener is matched
            executor.spin_once(timeout_sec=0.05)
            if all(talker.count_subscribers(topic) for topic in ['corner', *floats]):
                break
        for tick in range(1, 6):
            publisher.publish(tick * 1_500_000_000, _state(tick))
        for _ in range(200):
            executor.spin_once(timeout_sec=0.05)
            if len(joint_states) == 5 and all(len(values) == 5 for values in floats.values()):
                break
        executor.shutdown()
        listener.destroy_node()
        talker.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return publisher.serialised, joint_states, floats


@pytest.mark.parametrize('serialised', [True, False], ids=['serialised', 'typed'])
def test_another_state_shape_is_published_field_by_field(serialised, monkeypatch):
    used, joint_states, floats = _publish_and_receive(serialised, monkeypatch)
    assert used is serialised
    assert len(joint_states) == 5
    for tick, message in enumerate(joint_states, start=1):
        state = _state(tick)
        assert (message.header.stamp.sec, message.header.stamp.nanosec) == divmod(
            tick * 1_500_000_000, 1_000_000_000)
        assert list(message.name) == ['arm_joint', 'strut_joint']
        assert list(message.position) == [state.arm_angle, state.strut_length]
        assert list(message.velocity) == [state.arm_rate, state.strut_velocity]
        assert len(message.effort) == 0
    states = [_state(tick) for tick in range(1, 6)]
    for topic, values in floats.items():
        assert values == [getattr(state, topic) for state in states]


@pytest.fixture
def talker():
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('talker', context=context)
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def test_a_field_the_state_lacks_is_refused_by_name(talker):
    with pytest.raises(ValueError, match="'wheel_travel' is not a state field"):
        StatePublisher(talker, CornerState._fields, ['arm_joint'], ['arm_angle'],
                       ['arm_rate'], ['wheel_travel'])
    with pytest.raises(ValueError, match='one position and one velocity field per joint'):
        StatePublisher(talker, CornerState._fields, ['arm_joint', 'strut_joint'],
                       ['arm_angle'], ['arm_rate'], [])


def test_bytes_go_to_the_handle_and_to_publish_without_one(talker, monkeypatch):
    """Serialised messages skip Publisher.publish's dispatch when rclpy has publish_raw."""
    publisher = talker.create_publisher(Float64, 'x', 1)
    assert state_publisher.bytes_publisher(publisher) == publisher.handle.publish_raw
    older = SimpleNamespace(handle=SimpleNamespace(), publish=lambda data: None)
    assert state_publisher.bytes_publisher(older) is older.publish
    sent = []
    monkeypatch.setattr(state_publisher, 'bytes_publisher',
                        lambda publisher: lambda data: sent.append((publisher.topic_name, data)))
    states = StatePublisher(talker, CornerState._fields, ['arm_joint'], ['arm_angle'],
                            ['arm_rate'], ['camber_angle'], joint_states_topic='corner')
    assert states.serialised
    states.publish(1_500_000_000, _state(1))
    assert [topic for topic, _ in sent] == ['/corner', '/camber_angle']
    assert all(isinstance(data, bytes) for _, data in sent)

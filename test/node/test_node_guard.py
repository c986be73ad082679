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

"""The node's central guard, driven tick by tick in this process (no DDS peer needed)."""

import math

from iscm_ros.kinematics import MechanismState
from iscm_ros.node import iscm_node as node_module, state_publisher
import pytest
import rclpy
from rclpy.context import Context
from ros_harness import random_domain_id

pytestmark = pytest.mark.ros


@pytest.fixture
def iscm_node():
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    instance = node_module.IscmNode(context=context)
    yield instance
    instance.destroy_node()
    rclpy.try_shutdown(context=context)


def test_invalid_samples_are_counted_and_never_published(iscm_node, monkeypatch):
    published = []
    monkeypatch.setattr(iscm_node, '_publish', lambda now_ns, state: published.append(state))
    verdicts = iter([False, True, True])
    real = node_module.is_publishable
    monkeypatch.setattr(node_module, 'is_publishable',
                        lambda state, config: next(verdicts) and real(state, config))
    for _ in range(3):
        iscm_node._tick()  # a guarded first tick must not break the next ones
    assert iscm_node.guarded_samples == 1
    assert len(published) == 2


def test_a_solver_exception_is_a_guarded_sample(iscm_node, monkeypatch):
    published = []
    monkeypatch.setattr(iscm_node, '_publish', lambda now_ns, state: published.append(state))

    def failing(*args):
        raise ZeroDivisionError('float division by zero')

    monkeypatch.setattr(node_module, 'solve_state', failing)
    iscm_node._tick()
    assert iscm_node.guarded_samples == 1 and not published


def test_is_publishable_refuses_nan_and_an_open_loop(iscm_node):
    config = iscm_node.config
    good = node_module.solve_state(config.geometry, 0.4, 15.0, 0.0)
    assert node_module.is_publishable(good, config)
    assert not node_module.is_publishable(good._replace(coupler_velocity=math.nan), config)
    assert not node_module.is_publishable(
        good._replace(coupler_length=good.coupler_length * (1 + 1e-6)), config)
    assert isinstance(good, MechanismState)


def test_typed_fallback_publishes_the_same_data(monkeypatch):
    """When the middleware's encoding is not ours, typed messages carry the same sample."""
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    monkeypatch.setattr(state_publisher, 'packers_agree', lambda pack, names: False)
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    try:
        iscm = node_module.IscmNode(context=context)
        assert not iscm._state_publisher.serialised
        listener = rclpy.create_node('listener', context=context)
        received = {'joint_states': [], 'coupler_length': []}
        listener.create_subscription(JointState, 'joint_states',
                                     received['joint_states'].append, 100)
        listener.create_subscription(Float64, 'coupler_length',
                                     lambda m: received['coupler_length'].append(m.data), 100)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(iscm)
        executor.add_node(listener)
        for _ in range(400):
            executor.spin_once(timeout_sec=0.05)
            if len(received['joint_states']) >= 20:
                break
        executor.shutdown()
        listener.destroy_node()
        iscm.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    messages = received['joint_states']
    assert len(messages) >= 20
    for message in messages:
        expected = node_module.solve_state(iscm.config.geometry, message.position[0],
                                           message.velocity[0])
        assert message.position[2] == pytest.approx(expected.coupler_length, abs=1e-15)
        assert list(message.name) == list(iscm.config.joint_names)
    lengths = {m.position[2] for m in messages}
    assert sum(value in lengths for value in received['coupler_length']) >= 10

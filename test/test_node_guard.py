"""The node's central guard, driven tick by tick in this process (no DDS peer needed)."""

import math

from iscm_ros import node as node_module
from iscm_ros.kinematics import MechanismState
import pytest
import rclpy
from rclpy.context import Context
from ros_harness import random_domain_id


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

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

"""Where a node's ticks come from: the spin loop's TickLoop, or an rclpy timer (in process)."""

import threading

from iscm_ros.node.iscm_node import IscmNode
from iscm_ros.node.macpherson_node import MacPhersonNode
from iscm_ros.node.runtime import make_executor, spin_until_shutdown
from iscm_ros.node.tick_loop import TickLoop
import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.task import Future
from ros_harness import random_domain_id

pytestmark = pytest.mark.ros
NODES = [IscmNode, MacPhersonNode]


@pytest.fixture
def context():
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    yield context
    rclpy.try_shutdown(context=context)


def _tick_timers(node):
    """Return the node's rclpy timers other than the 1 Hz diagnostics timer."""
    return [timer for timer in node.timers if timer is not node._diagnostics_timer]


@pytest.mark.parametrize('node_class', NODES)
def test_under_the_spin_loop_a_node_ticks_on_the_tick_loop(context, node_class):
    loop = TickLoop()
    node = node_class(context=context, tick_loop=loop)
    try:
        assert _tick_timers(node) == []
        [timer] = loop.timers
        assert timer.period_ns == round(1e9 / node.config.publish_rate)
        node._stop_ticks()  # what deactivate and cleanup do
        assert loop.timers == ()
    finally:
        node.destroy_node()


@pytest.mark.parametrize('node_class', NODES)
def test_sim_time_and_other_executors_keep_an_rclpy_timer(context, node_class):
    loop = TickLoop()
    node = node_class(context=context, tick_loop=loop,
                      parameter_overrides=[Parameter('use_sim_time', value=True)])
    plain = node_class(context=context)  # in someone else's executor: no loop at all
    try:
        assert loop.timers == ()
        for each in (node, plain):
            [timer] = _tick_timers(each)
            assert timer.timer_period_ns == round(1e9 / each.config.publish_rate)
    finally:
        node.destroy_node()
        plain.destroy_node()


@pytest.fixture
def default_context():
    """Initialise the default context: spin_until_shutdown runs while rclpy.ok()."""
    rclpy.init(domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    yield
    rclpy.try_shutdown()


@pytest.mark.parametrize('node_class', NODES)
def test_spin_until_shutdown_runs_the_ticks_at_the_publish_rate(default_context, node_class):
    loop = TickLoop()
    node = node_class(tick_loop=loop)
    published = []
    publish = node._state_publisher.publish
    node._state_publisher.publish = lambda *args: published.append(publish(*args))
    executor = make_executor('events')
    executor.add_node(node)
    stop = Future()
    window = 0.5
    threading.Timer(window, lambda: stop.set_result(True)).start()
    try:
        spin_until_shutdown(executor, stop, loop)
    finally:
        executor.shutdown()
        node.destroy_node()
    expected = window * node.config.publish_rate  # 50 at the default 100 Hz
    # Behaviour, not timing: it ticks, about at its rate (a loaded machine loses a few).
    assert 0.5 * expected <= len(published) <= expected + 2


@pytest.mark.parametrize('node_class', NODES)
def test_a_publish_rate_change_leaves_one_loop_timer_at_the_new_period(context, node_class):
    loop = TickLoop()
    node = node_class(context=context, tick_loop=loop)
    try:
        [result] = node.set_parameters([Parameter('publish_rate', value=250.0)])
        assert result.successful, result.reason
        [timer] = loop.timers
        assert timer.period_ns == 4_000_000
        assert _tick_timers(node) == []
    finally:
        node.destroy_node()


@pytest.mark.parametrize('node_class', NODES)
def test_use_sim_time_cannot_change_at_runtime(context, node_class):
    """The ticks' clock is chosen at start-up: a change would tick on one, stamp with another."""
    node = node_class(context=context, tick_loop=TickLoop())
    try:
        [result] = node.set_parameters([Parameter('use_sim_time', value=True)])
        assert not result.successful
        assert result.reason.startswith('use_sim_time = True: read once at start-up')
        assert node.get_parameter('use_sim_time').value is False
        [result] = node.set_parameters([Parameter('use_sim_time', value=False)])
        assert result.successful  # the value in force: nothing changes
    finally:
        node.destroy_node()

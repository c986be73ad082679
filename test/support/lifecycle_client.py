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

"""A managed node driven from a test: ~/change_state, ~/get_state, and what each proves."""

import time
from typing import Any, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticStatus
from iscm_ros.node.diagnostics import LIFECYCLE_STATE_KEY
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from ros_harness import Listener

#: Names of the lifecycle services rclpy's LifecycleNodeMixin adds under the node's name.
LIFECYCLE_SERVICES = ('change_state', 'get_state', 'get_available_states',
                      'get_available_transitions', 'get_transition_graph')


def _call(listener: Listener, node: str, service_type: Any, name: str, request: Any,
          timeout: float = 10.0) -> Any:
    client = listener.node.create_client(service_type, f'{node}/{name}')
    try:
        assert client.wait_for_service(timeout_sec=timeout), f'{node}/{name} not available'
        future = client.call_async(request)
        assert listener.wait_for(future.done, timeout), f'{node}/{name} did not answer'
        return future.result()
    finally:
        listener.node.destroy_client(client)


def change_state(listener: Listener, node: str, transition_id: int) -> bool:
    """Call ``node``'s ~/change_state with ``transition_id``; return its success."""
    request = ChangeState.Request(transition=Transition(id=transition_id))
    return _call(listener, node, ChangeState, 'change_state', request).success


def get_state(listener: Listener, node: str) -> str:
    """Call ``node``'s ~/get_state; return the label of the current state."""
    return _call(listener, node, GetState, 'get_state', GetState.Request()).current_state.label


def has_lifecycle_services(listener: Listener, node: str) -> bool:
    """Whether any lifecycle service of ``node`` is on the graph."""
    names = {name for name, _ in listener.node.get_service_names_and_types()}
    return any(f'{node}/{service}' in names for service in LIFECYCLE_SERVICES)


def wait_for_lifecycle_status(listener: Listener, state: str, topic: str = '/diagnostics',
                              level: Optional[bytes] = None) -> DiagnosticStatus:
    """
    Wait for a status on ``topic`` naming lifecycle ``state``, received from now on; return it.

    With ``level``, only a status of that level counts (one published before a transition
    may land after it).  The other topics' messages are kept: a caller may still read
    what arrived before.
    """
    start = len(listener.received(topic))

    def matching():
        for array in listener.received(topic)[start:]:
            for status in array.status:
                values = {value.key: value.value for value in status.values}
                if values.get(LIFECYCLE_STATE_KEY) == state \
                        and (level is None or status.level == level):
                    return status
        return None
    assert listener.wait_for(lambda: matching() is not None), state
    return matching()


def assert_healthy(status: DiagnosticStatus) -> None:
    """
    Assert that a node's status is OK, or WARN or ERROR for its achieved rate alone.

    A loaded host delays the ticks of an active node below 95 % (WARN) or even 50 %
    (ERROR) of publish_rate for a window or two: the node says so, rightly
    (``rate ... < 95% of publish_rate ...``); any other complaint fails.
    """
    assert status.level == DiagnosticStatus.OK or is_rate_only(status), status


def is_rate_only(status: DiagnosticStatus) -> bool:
    """Tell whether a status's only complaint is the achieved rate (a loaded host)."""
    return status.message.startswith('rate ') and 'of publish_rate' in status.message \
        and ';' not in status.message


def transition(listener: Listener, node: str, transition_id: int, state: str,
               hardware_id: str = '') -> DiagnosticStatus:
    """
    Make one transition of ``node``; assert it succeeded into ``state``, reported healthy.

    Returns the diagnostics status naming ``state`` (of ``hardware_id`` when given).
    """
    assert change_state(listener, node, transition_id), (node, transition_id)
    assert get_state(listener, node) == state
    status = wait_for_lifecycle_status(listener, state)
    assert_healthy(status)
    assert not hardware_id or status.hardware_id == hardware_id, status
    return status


def wait_until_quiet(listener: Listener, topics: Sequence[str], quiet: float = 0.5,
                     timeout: float = 30.0) -> None:
    """Wait until none of ``topics`` received anything for ``quiet`` seconds."""
    def total() -> int:
        return sum(len(listener.received(topic)) for topic in topics)
    deadline = time.monotonic() + timeout
    count, since = total(), time.monotonic()
    while time.monotonic() - since < quiet:
        assert time.monotonic() < deadline, f'{topics} never fell silent'
        time.sleep(0.02)
        if total() != count:
            count, since = total(), time.monotonic()


def assert_silent(listener: Listener, topics: Sequence[str], seconds: float) -> None:
    """
    Assert that none of ``topics`` carries anything for ``seconds``.

    First the samples in flight when the transition returned land (however late a loaded
    host delivers them): a node that keeps publishing never falls quiet and fails here.
    """
    wait_until_quiet(listener, topics)
    listener.clear()
    time.sleep(seconds)
    assert sum(len(listener.received(topic)) for topic in topics) == 0


def check_a_failed_activation_goes_to_error_processing(node_class, domain_id: int,
                                                       monkeypatch, capfd) -> None:
    """Check that a raising transition (in this process) leads to on_error, then recovery."""
    import rclpy
    from rclpy.context import Context
    from rclpy.lifecycle import TransitionCallbackReturn
    from rclpy.parameter import Parameter

    context = Context()
    rclpy.init(context=context, domain_id=domain_id,
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = node_class(context=context, parameter_overrides=[Parameter('managed', value=True)])
    try:
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS

        def failing() -> None:
            raise RuntimeError('timer refused')

        monkeypatch.setattr(node, '_start_ticks', failing)
        assert node.trigger_activate() == TransitionCallbackReturn.ERROR
        # on_error released the outputs and went back to unconfigured.
        assert node.lifecycle_state == 'unconfigured'
        assert node.config is None
        assert not [p for p in node.publishers if p.topic_name.endswith('/joint_states')]
        monkeypatch.undo()
        assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
        assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
        assert node.lifecycle_state == 'active'
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    errors = capfd.readouterr().err
    assert 'activate failed: RuntimeError: timer refused' in errors
    assert 'error processing after a failed transition from inactive' in errors
    assert 'Traceback' not in errors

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

"""A managed node driven from a test: the standard ~/change_state and ~/get_state services."""

import time
from typing import Any, Sequence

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


def wait_for_lifecycle_status(listener: Listener, state: str,
                              topic: str = '/diagnostics') -> DiagnosticStatus:
    """Clear, then wait for a status on ``topic`` naming lifecycle ``state``; return it."""
    def matching():
        for array in listener.received(topic):
            for status in array.status:
                values = {value.key: value.value for value in status.values}
                if values.get(LIFECYCLE_STATE_KEY) == state:
                    return status
        return None
    listener.clear()
    assert listener.wait_for(lambda: matching() is not None, 5.0), state
    return matching()


def assert_silent(listener: Listener, topics: Sequence[str], seconds: float) -> None:
    """Assert that none of ``topics`` carries anything for ``seconds``."""
    time.sleep(0.3)  # samples already in flight when the transition returned
    listener.clear()
    time.sleep(seconds)
    assert sum(len(listener.received(topic)) for topic in topics) == 0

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

"""iscm_node with managed:=true over real DDS: every transition through ~/change_state."""

import signal
import textwrap
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from helpers import angle_difference
from iscm_ros.node.iscm_node import IscmNode
from lifecycle_client import (assert_silent, change_state,
                              check_a_failed_activation_goes_to_error_processing, get_state,
                              transition, wait_for_lifecycle_status, wait_until_quiet)
from lifecycle_msgs.msg import Transition
import pytest
from ros_harness import Listener, NodeProcess, set_parameters, stamp_ns
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros

NODE = '/iscm_node'
#: Slow enough that the crank angle never wraps between two compared samples.
CRANK_VELOCITY = 1.0
#: Long enough that a crank running on through the pause would be seen at once.
PAUSE = 1.5
STATE_TOPICS = ('/joint_states', '/coupler_length', '/mechanism_markers')


def subscribe(listener: Listener) -> None:
    listener.subscribe('/joint_states', JointState)
    listener.subscribe('/coupler_length', Float64)
    listener.subscribe('/mechanism_markers', MarkerArray)
    listener.subscribe('/diagnostics', DiagnosticArray)


def test_every_transition_and_a_continuous_resume(domain):
    parameters = {'managed': True, 'crank_velocity': CRANK_VELOCITY}
    with Listener(domain) as listener, NodeProcess(domain, parameters=parameters) as node:
        subscribe(listener)
        assert get_state(listener, NODE) == 'unconfigured'
        assert wait_for_lifecycle_status(listener, 'unconfigured').level == DiagnosticStatus.OK
        assert_silent(listener, STATE_TOPICS, PAUSE)

        transition(listener, NODE, Transition.TRANSITION_CONFIGURE, 'inactive')
        assert_silent(listener, STATE_TOPICS, PAUSE)

        transition(listener, NODE, Transition.TRANSITION_ACTIVATE, 'active')
        assert len(listener.wait_for_messages('/joint_states', 50)) >= 50
        assert listener.wait_for_messages('/mechanism_markers', 1)

        transition(listener, NODE, Transition.TRANSITION_DEACTIVATE, 'inactive')
        wait_until_quiet(listener, STATE_TOPICS)  # the last sample published has landed
        last = listener.received('/joint_states')[-1]
        assert_silent(listener, STATE_TOPICS, PAUSE)
        # A runtime set while inactive applies from the frozen angle on.
        velocity = 2.0 * CRANK_VELOCITY
        assert set_parameters(listener, NODE, {'crank_velocity': velocity})[0].successful
        assert_silent(listener, STATE_TOPICS, 0.5)

        sent_ns = time.time_ns()  # the node stamps with the same (system) clock
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        resumed = listener.wait_for_messages('/joint_states', 20)
        assert len(resumed) >= 20
        first = resumed[0]
        # Re-anchored at activation (after sent_ns) on the last sample's angle: the advance
        # is at most omega2 * (first stamp - sent_ns); running on through the pause would
        # add omega2 * PAUSE.
        advance = angle_difference(first.position[0], last.position[0])
        assert 0.0 < advance <= velocity * (stamp_ns(first) - sent_ns) * 1e-9 + 1e-12
        assert stamp_ns(first) - stamp_ns(last) > PAUSE * 1e9
        assert first.velocity[0] == velocity
        for earlier, later in zip(resumed, resumed[1:]):
            dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
            step = angle_difference(later.position[0], earlier.position[0])
            assert step == pytest.approx(velocity * dt, abs=1e-9)

        assert change_state(listener, NODE, Transition.TRANSITION_DEACTIVATE)
        transition(listener, NODE, Transition.TRANSITION_CLEANUP, 'unconfigured')
        assert_silent(listener, STATE_TOPICS, PAUSE)

        # Configured again from scratch: the publishers come back.
        assert change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        listener.clear()
        assert listener.wait_for_messages('/joint_states', 10)

        transition(listener, NODE, Transition.TRANSITION_ACTIVE_SHUTDOWN, 'finalized')
        assert_silent(listener, STATE_TOPICS, PAUSE)
        assert node.process.poll() is None
        status, _ = node.stop(signal.SIGINT)
    assert status == 0, node.stderr
    assert 'Traceback' not in node.stderr + node.stdout


def test_a_bad_parameter_file_fails_configure_cleanly(domain, tmp_path):
    params_file = tmp_path / 'bad.yaml'
    params_file.write_text(textwrap.dedent("""\
        iscm_node:
          ros__parameters:
            managed: true
            slider_offset: 0.025
        """))
    with Listener(domain) as listener, NodeProcess(domain, params_file=str(params_file)) as node:
        subscribe(listener)
        assert get_state(listener, NODE) == 'unconfigured'
        assert not change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert get_state(listener, NODE) == 'unconfigured'
        assert node.process.poll() is None
        status = wait_for_lifecycle_status(listener, 'unconfigured',
                                           level=DiagnosticStatus.ERROR)
        assert 'slider_offset = 0.025' in status.message
        assert_silent(listener, STATE_TOPICS, 0.5)

        # Fixing the value at run time makes the next configure succeed.
        assert set_parameters(listener, NODE, {'slider_offset': 0.005})[0].successful
        assert change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert get_state(listener, NODE) == 'inactive'
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        assert listener.wait_for_messages('/joint_states', 5)
        exit_status, _ = node.stop(signal.SIGINT)
    assert exit_status == 0, node.stderr
    refusals = [line for line in node.stderr.splitlines() if 'configure refused' in line]
    assert len(refusals) == 1, node.stderr
    assert '[ERROR]' in refusals[0] and 'slider_offset = 0.025' in refusals[0]
    assert 'Traceback' not in node.stderr + node.stdout


def test_an_unmanaged_node_has_no_lifecycle_services(domain):
    with Listener(domain) as listener, NodeProcess(domain):
        subscribe(listener)

        def services():
            return {name for name, _ in listener.node.get_service_names_and_types()}
        assert listener.wait_for(lambda: f'{NODE}/get_parameters' in services())
        assert not any(name.startswith(f'{NODE}/') and name.endswith(
            ('change_state', 'get_state', 'get_available_states', 'get_available_transitions',
             'get_transition_graph')) for name in services())
        assert listener.wait_for_messages('/joint_states', 5)


def test_an_exception_in_a_transition_goes_to_error_processing(domain, monkeypatch, capfd):
    # In this process: a transition can only be made to raise from inside.
    check_a_failed_activation_goes_to_error_processing(IscmNode, domain, monkeypatch, capfd)

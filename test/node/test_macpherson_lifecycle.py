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

"""macpherson_node with managed:=true over real DDS: every transition through ~/change_state."""

import math
import signal
import textwrap
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from helpers import angle_difference
from iscm_ros.node.macpherson_node import MacPhersonNode
from lifecycle_client import (assert_silent, change_state,
                              check_a_failed_activation_goes_to_error_processing, get_state,
                              has_lifecycle_services, transition, wait_for_lifecycle_status,
                              wait_until_quiet)
from lifecycle_msgs.msg import Transition
from macpherson_harness import (assert_joint_states_are_the_corner_on_the_shaker, CONFIG,
                                corner_node, file_config, shaker_phase)
import pytest
from ros_harness import Listener, set_parameters, stamp_ns
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros

NAMESPACE = '/rig'
NODE = f'{NAMESPACE}/macpherson_node'
#: Slow enough that the shaker phase never wraps between two compared samples.
FREQUENCY = 0.1
#: Long enough that a shaker running on through the pause would be seen at once.
PAUSE = 1.5
STATE_TOPICS = tuple(f'{NAMESPACE}/{topic}' for topic in (
    'joint_states', 'wheel_travel', 'mechanism_markers'))


def subscribe(listener: Listener) -> None:
    listener.subscribe(f'{NAMESPACE}/joint_states', JointState)
    listener.subscribe(f'{NAMESPACE}/wheel_travel', Float64)
    listener.subscribe(f'{NAMESPACE}/mechanism_markers', MarkerArray)
    listener.subscribe('/diagnostics', DiagnosticArray)


def wait_for_status(listener: Listener, state: str, level=None) -> DiagnosticStatus:
    """Wait for the status of this node naming lifecycle ``state`` (at ``level``); return it."""
    status = wait_for_lifecycle_status(listener, state, level=level)
    assert status.hardware_id == NODE and 'corner kinematics' in status.name
    return status


def test_every_transition_and_a_continuous_resume(domain):
    corner = file_config(CONFIG).corner
    parameters = {'managed': True, 'drive.frequency': FREQUENCY}
    with Listener(domain) as listener, corner_node(domain, namespace=NAMESPACE,
                                                   parameters=parameters) as node:
        subscribe(listener)
        assert get_state(listener, NODE) == 'unconfigured'
        assert wait_for_status(listener, 'unconfigured').level == DiagnosticStatus.OK
        assert_silent(listener, STATE_TOPICS, PAUSE)

        transition(listener, NODE, Transition.TRANSITION_CONFIGURE, 'inactive', NODE)
        assert_silent(listener, STATE_TOPICS, PAUSE)

        transition(listener, NODE, Transition.TRANSITION_ACTIVATE, 'active', NODE)
        before = listener.wait_for_messages(f'{NAMESPACE}/joint_states', 50)
        assert len(before) >= 50
        assert listener.wait_for_messages(f'{NAMESPACE}/mechanism_markers', 1)

        transition(listener, NODE, Transition.TRANSITION_DEACTIVATE, 'inactive', NODE)
        wait_until_quiet(listener, STATE_TOPICS)  # the last sample published has landed
        active = listener.received(f'{NAMESPACE}/joint_states')
        last = active[-1]
        assert_silent(listener, STATE_TOPICS, PAUSE)
        # A runtime set while inactive applies from the frozen phase on.
        faster = 2.0 * FREQUENCY
        assert set_parameters(listener, NODE, {'drive.frequency': faster})[0].successful
        assert_silent(listener, STATE_TOPICS, 0.5)

        sent_ns = time.time_ns()  # the node stamps with the same (system) clock
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        resumed = listener.wait_for_messages(f'{NAMESPACE}/joint_states', 20)
        assert len(resumed) >= 20
        first = resumed[0]
        # Re-anchored at activation (after sent_ns) on the last sample's phase: the advance
        # is at most 2 pi f (first stamp - sent_ns); running on through the pause would add
        # 2 pi f PAUSE.
        advance = angle_difference(shaker_phase(first, corner, faster)[1],
                                   shaker_phase(last, corner, FREQUENCY)[1])
        assert 0.0 < advance <= 2.0 * math.pi * faster * (stamp_ns(first) - sent_ns) * 1e-9 \
            + 1e-9
        assert stamp_ns(first) - stamp_ns(last) > PAUSE * 1e9
        assert_joint_states_are_the_corner_on_the_shaker(active, corner, FREQUENCY)
        assert_joint_states_are_the_corner_on_the_shaker(resumed, corner, faster)

        assert change_state(listener, NODE, Transition.TRANSITION_DEACTIVATE)
        transition(listener, NODE, Transition.TRANSITION_CLEANUP, 'unconfigured', NODE)
        assert_silent(listener, STATE_TOPICS, PAUSE)

        # Configured again from scratch: the publishers come back.
        assert change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        listener.clear()
        assert listener.wait_for_messages(f'{NAMESPACE}/joint_states', 10)

        transition(listener, NODE, Transition.TRANSITION_ACTIVE_SHUTDOWN, 'finalized', NODE)
        assert_silent(listener, STATE_TOPICS, PAUSE)
        assert node.process.poll() is None
        status, _ = node.stop(signal.SIGINT)
    assert status == 0, node.stderr
    assert 'Traceback' not in node.stderr + node.stdout


def test_a_bad_parameter_file_fails_configure_cleanly(domain, tmp_path):
    params_file = tmp_path / 'bad.yaml'
    params_file.write_text(textwrap.dedent("""\
        /**:
          ros__parameters:
            managed: true
            drive:
              amplitude: 0.1
        """))
    with Listener(domain) as listener, corner_node(domain, namespace=NAMESPACE,
                                                   params_file=str(params_file)) as node:
        subscribe(listener)
        assert get_state(listener, NODE) == 'unconfigured'
        assert not change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert get_state(listener, NODE) == 'unconfigured'
        assert node.process.poll() is None
        status = wait_for_status(listener, 'unconfigured', level=DiagnosticStatus.ERROR)
        assert 'drive.offset = 0.0 m, drive.amplitude = 0.1 m' in status.message
        assert_silent(listener, STATE_TOPICS, 0.5)

        # Fixing the value at run time makes the next configure succeed.
        assert set_parameters(listener, NODE, {'drive.amplitude': 0.05})[0].successful
        assert change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
        assert get_state(listener, NODE) == 'inactive'
        assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)
        assert listener.wait_for_messages(f'{NAMESPACE}/joint_states', 5)
        exit_status, _ = node.stop(signal.SIGINT)
    assert exit_status == 0, node.stderr
    refusals = [line for line in node.stderr.splitlines() if 'configure refused' in line]
    assert len(refusals) == 1, node.stderr
    assert '[ERROR]' in refusals[0] and 'drive.amplitude = 0.1 m' in refusals[0]
    assert 'Traceback' not in node.stderr + node.stdout


def test_an_unmanaged_node_has_no_lifecycle_services(domain):
    with Listener(domain) as listener, corner_node(domain, namespace=NAMESPACE):
        subscribe(listener)
        assert listener.wait_for(lambda: f'{NODE}/get_parameters' in {
            name for name, _ in listener.node.get_service_names_and_types()})
        assert not has_lifecycle_services(listener, NODE)
        assert listener.wait_for_messages(f'{NAMESPACE}/joint_states', 5)


def test_an_exception_in_a_transition_goes_to_error_processing(domain, monkeypatch, capfd):
    # In this process: a transition can only be made to raise from inside.
    check_a_failed_activation_goes_to_error_processing(MacPhersonNode, domain, monkeypatch,
                                                       capfd)

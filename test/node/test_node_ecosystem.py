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

"""iscm_node's markers and diagnostics over real DDS."""

import time

from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.kinematics.points import mechanism_points
from lifecycle_client import assert_healthy
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_harness import Listener, NodeProcess, random_domain_id
from sensor_msgs.msg import JointState
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_markers_follow_the_mechanism_and_reach_late_subscribers():
    domain = random_domain_id()
    with NodeProcess(domain, namespace='/viz', parameters={'frame_id': 'strut_base'}):
        with Listener(domain) as listener:
            listener.subscribe('/viz/joint_states', JointState)
            listener.wait_for_messages('/viz/joint_states', 5)
            # Joining late: the latched topic still delivers the full picture at once.
            time.sleep(0.5)
            listener.subscribe('/viz/mechanism_markers', MarkerArray, qos=LATCHED)
            arrays = listener.wait_for_messages('/viz/mechanism_markers', 5)
            states = listener.received('/viz/joint_states')
    assert len(arrays) >= 5
    first, last = arrays[0], arrays[-1]
    ids = [m.id for m in last.markers]
    assert len(ids) == len(set(ids)) and len(ids) >= 6
    assert {m.header.frame_id for m in last.markers} == {'strut_base'}
    # The moving markers carry the state of the JointState with the same stamp.
    by_stamp = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in states}
    matched = 0
    for array in arrays:
        stamps = {(m.header.stamp.sec, m.header.stamp.nanosec) for m in array.markers
                  if m.header.stamp.sec}
        for stamp in stamps & by_stamp.keys():
            joint_state = by_stamp[stamp]
            state = solve_state(Geometry(), joint_state.position[0], joint_state.velocity[0])
            points = mechanism_points(Geometry(), state)
            coordinates = {(round(p.x, 12), round(p.y, 12)) for m in array.markers
                           for p in m.points}
            assert (round(points.a[0], 12), round(points.a[1], 12)) in coordinates
            assert (round(points.b[0], 12), round(points.b[1], 12)) in coordinates
            matched += 1
    assert matched >= 1
    assert first.markers and all(m.ns == 'iscm' for m in first.markers)


def test_diagnostics_report_the_achieved_rate():
    domain = random_domain_id()
    with Listener(domain) as listener, NodeProcess(domain, namespace='/diag',
                                                   parameters={'publish_rate': 200.0}):
        listener.subscribe('/diagnostics', DiagnosticArray)
        arrays = listener.wait_for_messages('/diagnostics', 6)
    assert len(arrays) >= 6
    status = arrays[-1].status[0]
    assert status.hardware_id == '/diag/iscm_node'
    values = {kv.key: kv.value for kv in status.values}
    assert_healthy(status)
    # Each 1 s window after the first (which the start cuts) reports a rate up to
    # publish_rate, and the status says so exactly when it is below 95 % of it (a loaded
    # host's late ticks): what the node achieved is the host's, what it reports is ours.
    for array in arrays[1:]:
        status = array.status[0]
        values = {kv.key: kv.value for kv in status.values}
        rate = float(values['achieved rate [Hz]'])
        assert 0.0 < rate <= 1.05 * 200.0 and int(values['samples in window']) > 0, values
        assert (rate >= 0.95 * 200.0) != status.message.startswith('rate '), (rate, status)
    assert float(values['publish_rate [Hz]']) == 200.0
    assert values['guarded samples total'] == '0'

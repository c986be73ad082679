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

"""Four iscm_node processes in four namespaces: each carries its own, correct data."""

import os

from iscm_ros.parameters import build_config, load_parameter_file
import pytest
from ros_harness import (assert_matches_kinematics, Listener, matches_kinematics, NodeProcess,
                         random_domain_id, REPO)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.ros

FOUR_CORNERS = os.path.join(REPO, 'config', 'four_corners.yaml')
CORNERS = ('front_left', 'front_right', 'rear_left', 'rear_right')


def test_four_namespaced_mechanisms_do_not_interfere():
    domain = random_domain_id()
    configs = {corner: build_config(load_parameter_file(FOUR_CORNERS, namespace=f'/{corner}'))
               for corner in CORNERS}
    # The file really describes four different mechanisms.
    assert len({(c.geometry, c.initial_crank_angle) for c in configs.values()}) == 4
    nodes = [NodeProcess(domain, params_file=FOUR_CORNERS, namespace=f'/{corner}')
             for corner in CORNERS]
    with Listener(domain) as listener:
        for corner in CORNERS:
            listener.subscribe(f'/{corner}/joint_states', JointState)
            listener.subscribe(f'/{corner}/coupler_length', Float64)
        for node in nodes:
            node.__enter__()
        try:
            received = {corner: listener.wait_for_messages(f'/{corner}/joint_states', 100)
                        for corner in CORNERS}
            publishers = {corner: listener.node.count_publishers(f'/{corner}/joint_states')
                          for corner in CORNERS}
            lengths = {corner: [m.data for m in listener.received(f'/{corner}/coupler_length')]
                       for corner in CORNERS}
        finally:
            for node in nodes:
                assert node.stop()[0] == 0
    for corner in CORNERS:
        messages = received[corner]
        assert len(messages) >= 100, corner
        assert publishers[corner] == 1, corner
        assert_matches_kinematics(messages, configs[corner].geometry)
        # Each namespace's coupler lengths are its own JointStates' lengths, nobody else's.
        own = {m.position[2] for m in messages}
        matched = [value in own for value in lengths[corner]]
        assert sum(matched) >= 50, corner
        # ... and no sample of it is another corner's mechanism (front_left and front_right
        # share their lengths, so equal coupler lengths alone would not tell them apart).
        for other in CORNERS:
            if other != corner:
                strays = [m for m in messages if matches_kinematics(m, configs[other].geometry)]
                assert not strays, (corner, other, strays[:1])

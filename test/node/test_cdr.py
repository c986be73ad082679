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

"""
The pre-serialised messages decode to exactly the intended messages.

rclpy's own JointState bytes cannot be compared byte for byte: their padding
bytes are uninitialised memory.
"""

from hypothesis import given, settings, strategies as st
from iscm_ros.node.cdr import joint_state_packer, pack_float64, packers_agree
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.ros

doubles = st.floats(allow_nan=False)
# ROS strings are NUL-terminated UTF-8 (iscm_ros.parameters refuses NUL and lone surrogates).
name = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\0'),
               min_size=1, max_size=9)
names = st.lists(name, min_size=3, max_size=3, unique=True)


def _check_decodes(joint_names, sec, nanosec, positions, velocities):
    pack = joint_state_packer('', joint_names)
    message = deserialize_message(pack(sec, nanosec, positions, velocities), JointState)
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (sec, nanosec)
    assert message.header.frame_id == ''
    assert list(message.name) == joint_names
    assert list(message.position) == positions
    assert list(message.velocity) == velocities
    assert len(message.effort) == 0
    assert packers_agree(pack, joint_names)


@settings(max_examples=300, deadline=None)
@given(joint_names=names, sec=st.integers(0, 2**31 - 1), nanosec=st.integers(0, 10**9 - 1),
       values=st.lists(doubles, min_size=6, max_size=6))
def test_joint_state_bytes_decode_to_the_message(joint_names, sec, nanosec, values):
    _check_decodes(joint_names, sec, nanosec, values[:3], values[3:])


@settings(max_examples=100, deadline=None)
@given(data=st.data(), joint_names=st.lists(name, min_size=1, max_size=7, unique=True))
def test_any_number_of_joints_decodes_to_the_message(data, joint_names):
    """Other nodes (e.g. a MacPherson corner) publish other joint counts through one packer."""
    count = len(joint_names)
    values = data.draw(st.lists(doubles, min_size=2 * count, max_size=2 * count))
    _check_decodes(joint_names, 3, 4, values[:count], values[count:])


@settings(max_examples=200, deadline=None)
@given(value=doubles)
def test_float64_bytes_equal_rclpy_serialisation(value):
    assert pack_float64(value) == serialize_message(Float64(data=value))


def test_a_wrong_layout_is_detected():
    pack = joint_state_packer('', ['a', 'b', 'c'])
    assert not packers_agree(pack, ['a', 'b', 'd'])
    assert not packers_agree(lambda *args: b'\x00\x01\x00\x00', ['a', 'b', 'c'])
    with pytest.raises(ValueError, match='at least one joint'):
        joint_state_packer('', [])

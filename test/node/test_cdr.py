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

import struct

from hypothesis import given, settings, strategies as st
from iscm_ros.node.cdr import (joint_state_packer, JointStateFields, pack_float64, packers_agree,
                               unpack_joint_state, unpacker_agrees)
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


# --- reading a JointState taken raw (the drive input) ------------------------------------
any_doubles = st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5)
any_text = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\0'),
                   max_size=12)


@settings(max_examples=300, deadline=None)
@given(sec=st.integers(-2**31, 2**31 - 1), nanosec=st.integers(0, 2**32 - 1),
       frame_id=any_text, joint_names=st.lists(any_text, max_size=5),
       positions=any_doubles, velocities=any_doubles, effort=any_doubles)
def test_any_serialised_joint_state_reads_back_field_for_field(
        sec, nanosec, frame_id, joint_names, positions, velocities, effort):
    """What rclpy serialises (any lengths, empty names, NaN): read back exactly, bit for bit."""
    message = JointState(name=joint_names, position=positions, velocity=velocities,
                         effort=effort)
    message.header.stamp.sec, message.header.stamp.nanosec = sec, nanosec
    message.header.frame_id = frame_id
    fields = unpack_joint_state(serialize_message(message))
    assert fields.stamp_ns == sec * 1_000_000_000 + nanosec
    assert fields.names == tuple(joint_names)
    for read, sent in ((fields.positions, positions), (fields.velocities, velocities)):
        assert [struct.pack('<d', v) for v in read] == [struct.pack('<d', v) for v in sent]


def test_the_reader_agrees_with_rclpy_and_with_the_packer():
    assert unpacker_agrees()
    pack = joint_state_packer('', ['lower_arm_joint', 'strut_top_joint', 'strut_joint'])
    assert unpack_joint_state(pack(4, 5, (1.0, 2.0, 3.0), (-1.0, -2.0, -3.0))) == \
        JointStateFields(4_000_000_005, ('lower_arm_joint', 'strut_top_joint', 'strut_joint'),
                         (1.0, 2.0, 3.0), (-1.0, -2.0, -3.0))


def test_bytes_that_are_not_a_little_endian_joint_state_raise_value_error():
    message = JointState(name=['crank_joint', 'slider_joint'], position=[1.0, 2.0],
                         velocity=[3.0, 4.0])
    message.header.frame_id = 'base_link'
    data = serialize_message(message)
    for end in range(len(data) - 8):  # every truncation before the velocities end
        with pytest.raises(ValueError):
            unpack_joint_state(data[:end])
    with pytest.raises(ValueError, match='not CDR little endian'):
        unpack_joint_state(b'\x00\x00' + data[2:])  # big endian
    corrupt = bytearray(data)
    corrupt[12:16] = struct.pack('<I', 2**31)  # the frame_id's length, far beyond the data
    with pytest.raises(ValueError, match='beyond'):
        unpack_joint_state(bytes(corrupt))

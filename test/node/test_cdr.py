"""
The pre-serialised messages decode to exactly the intended messages.

rclpy's own JointState bytes cannot be compared byte for byte: their padding
bytes are uninitialised memory.
"""

from hypothesis import given, settings, strategies as st
from iscm_ros.node.cdr import joint_state_packer, pack_float64, packers_agree
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

doubles = st.floats(allow_nan=False)
# ROS strings are NUL-terminated UTF-8 (iscm_ros.parameters refuses NUL and lone surrogates).
names = st.lists(st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\0'),
                         min_size=1, max_size=9),
                 min_size=3, max_size=3, unique=True)


@settings(max_examples=300, deadline=None)
@given(joint_names=names, sec=st.integers(0, 2**31 - 1), nanosec=st.integers(0, 10**9 - 1),
       values=st.lists(doubles, min_size=6, max_size=6))
def test_joint_state_bytes_decode_to_the_message(joint_names, sec, nanosec, values):
    pack = joint_state_packer('', joint_names)
    message = deserialize_message(pack(sec, nanosec, *values), JointState)
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (sec, nanosec)
    assert message.header.frame_id == ''
    assert list(message.name) == joint_names
    assert list(message.position) == values[:3]
    assert list(message.velocity) == values[3:]
    assert len(message.effort) == 0
    assert packers_agree(pack, joint_names)


@settings(max_examples=200, deadline=None)
@given(value=doubles)
def test_float64_bytes_equal_rclpy_serialisation(value):
    assert pack_float64(value) == serialize_message(Float64(data=value))


def test_a_wrong_layout_is_detected():
    pack = joint_state_packer('', ['a', 'b', 'c'])
    assert not packers_agree(pack, ['a', 'b', 'd'])
    assert not packers_agree(lambda *args: b'\x00\x01\x00\x00', ['a', 'b', 'c'])

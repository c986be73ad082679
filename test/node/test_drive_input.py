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

"""DriveInput in this process: raw and typed takes hand the drive the same sample."""

from types import SimpleNamespace

from iscm_ros.node import drive_input
import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.serialization import serialize_message
from ros_harness import random_domain_id
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.ros


class RecordingDrive:
    """Accepts every sample and keeps what it was offered."""

    gate = None

    def __init__(self) -> None:
        self.offers = []

    def offer(self, stamp_ns, names, positions, velocities, receipt_ns):
        self.offers.append((stamp_ns, list(names), list(positions), list(velocities)))
        return SimpleNamespace(verdict=SimpleNamespace(sample=True, detail=''))


@pytest.fixture
def node():
    context = Context()
    rclpy.init(context=context, domain_id=random_domain_id(),
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    instance = Node('drive_input_test', context=context)
    yield instance
    instance.destroy_node()
    rclpy.try_shutdown(context=context)


def _message() -> JointState:
    message = JointState(name=['crank_joint', 'other'], position=[1.25, -3.0],
                         velocity=[0.5, 0.0])
    message.header.stamp.sec, message.header.stamp.nanosec = 1000, 10_000_000
    message.header.frame_id = 'base_link'
    return message


def test_raw_and_typed_takes_offer_the_same_sample(node, monkeypatch):
    raw_drive, typed_drive = RecordingDrive(), RecordingDrive()
    accepted = []
    raw = drive_input.DriveInput(node, raw_drive, lambda *args: accepted.append(args))
    assert raw.raw and raw.subscription.raw  # the self-check passes on this middleware
    monkeypatch.setattr(drive_input, 'unpacker_agrees', lambda: False)
    typed = drive_input.DriveInput(node, typed_drive, lambda *args: accepted.append(args),
                                   topic='other_drive')
    assert not typed.raw and not typed.subscription.raw
    raw._receive_raw(serialize_message(_message()))
    typed._receive(_message())
    assert raw_drive.offers == typed_drive.offers == [
        (1000_010_000_000, ['crank_joint', 'other'], [1.25, -3.0], [0.5, 0.0])]
    assert len(accepted) == 2


def test_unreadable_bytes_are_dropped_with_one_warning(node):
    drive = RecordingDrive()
    warnings = []
    receiver = drive_input.DriveInput(node, drive, lambda *args: None)
    receiver._logger = SimpleNamespace(warning=warnings.append)
    data = serialize_message(_message())
    receiver._receive_raw(data[:-9])  # truncated: neither reader can read it
    assert drive.offers == []
    assert len(warnings) == 1 and 'dropped an unreadable' in warnings[0]
    assert warnings[0].startswith('/drive_joint_states: ')

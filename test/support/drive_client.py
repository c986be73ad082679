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

"""The test's side of a node's drive_joint_states: a publisher, the outputs, the status."""

from __future__ import annotations

import time
from typing import Callable, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import Listener
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

#: The drive's input topic, relative to the node's namespace.
DRIVE_TOPIC = 'drive_joint_states'
#: Samples 10 ms apart: well inside drive.timeout (0.5 s), so the estimator keeps its count.
STEP_NS = 10_000_000
START_NS = 1_000 * 1_000_000_000


def lossless(topic: str) -> dict:
    """Return the overrides that make the drive subscription of ``topic`` reliable, deep."""
    prefix = f'qos_overrides.{topic}.subscription'
    return {f'{prefix}.reliability': 'reliable', f'{prefix}.depth': 1000}


def joint_state(stamp: int, names: Sequence[str], positions: Sequence[float],
                velocities: Sequence[float] = ()) -> JointState:
    """Return a JointState stamped ``stamp`` [ns]."""
    message = JointState(name=list(names), position=[float(p) for p in positions],
                         velocity=[float(v) for v in velocities])
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
    return message


def values(status: DiagnosticStatus) -> dict:
    """Return a diagnostics status's key-value pairs as a dict."""
    return {value.key: value.value for value in status.values}


class Driver:
    """
    The test's side of one driven node: a publisher on its input and its outputs.

    ``node_name`` and ``status_name`` name the node and its diagnostics status;
    ``float_topics`` are the Float64 outputs to record beside joint_states, markers and
    /diagnostics.
    """

    def __init__(self, listener: Listener, namespace: str, node_name: str, status_name: str,
                 float_topics: Sequence[str], input_topic: str = DRIVE_TOPIC) -> None:
        self.listener = listener
        self.namespace = namespace
        self.hardware_id = f'{namespace}/{node_name}'
        self.status_name = status_name
        self.topic = input_topic if input_topic.startswith('/') \
            else f'{namespace}/{input_topic}'
        self.publisher = listener.node.create_publisher(
            JointState, self.topic, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        listener.subscribe(f'{namespace}/joint_states', JointState)
        for topic in float_topics:
            listener.subscribe(f'{namespace}/{topic}', Float64)
        listener.subscribe(f'{namespace}/mechanism_markers', MarkerArray)
        listener.subscribe('/diagnostics', DiagnosticArray)
        assert listener.wait_for(lambda: self.publisher.get_subscription_count() > 0), \
            f'the node never subscribed to {self.topic}'
        assert listener.wait_for(
            lambda: listener.node.count_publishers(f'{namespace}/joint_states') > 0)
        time.sleep(0.3)  # let the listener's subscriptions match the node's publishers

    def outputs(self, topic: str = 'joint_states') -> list:
        """Return what the listener received on the node's ``topic`` so far."""
        return self.listener.received(f'{self.namespace}/{topic}')

    def send(self, stamp: int, names, positions, velocities=()) -> None:
        """Publish one sample stamped ``stamp`` [ns]."""
        self.publisher.publish(joint_state(stamp, names, positions, velocities))

    def send_and_receive(self, stamp: int, names, positions, velocities=(),
                         timeout: float = 15.0):
        """Send one sample; return the joint_states it produced (fails on none)."""
        count = len(self.outputs())
        self.send(stamp, names, positions, velocities)
        assert self.listener.wait_for(lambda: len(self.outputs()) > count, timeout), \
            f'no output for the sample at {stamp} ns'
        return self.outputs()[count]

    def wait_for_counts(self, expected: dict, settle: float = 0.5,
                        timeout: float = 15.0) -> dict:
        """
        Wait until each output topic holds its ``expected`` count; return the counts.

        Then ``settle`` seconds more, so that a sample published too many is seen: the
        counts returned are those after it (the caller asserts they are still expected).
        """
        def counts() -> dict:
            return {topic: len(self.outputs(topic)) for topic in expected}
        self.listener.wait_for(lambda: counts() == expected, timeout)
        time.sleep(settle)
        return counts()

    def status(self) -> Optional[DiagnosticStatus]:
        """Find the node's newest diagnostics entry; None before the first."""
        for array in reversed(self.listener.received('/diagnostics')):
            for status in array.status:
                if status.name == self.status_name and status.hardware_id == self.hardware_id:
                    return status
        return None

    def wait_for_status(self, condition: Callable[[DiagnosticStatus], bool],
                        timeout: float = 15.0) -> DiagnosticStatus:
        """Wait for a status of the node that meets ``condition``; return it."""
        found = []

        def check() -> bool:
            status = self.status()
            if status is not None and condition(status):
                found.append(status)
                return True
            return False
        assert self.listener.wait_for(check, timeout), f'diagnostics: {self.status()}'
        return found[0]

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
The bench's DDS side: subscriptions to a node's state topics, in this process.

Raw (the CDR bytes are not deserialised; the JointState stamp is read from its fixed
offset) or typed (plain ``create_subscription`` of the message type, as most users
subscribe: rclpy deserialises every message into a Python object).
"""

from __future__ import annotations

import os
import struct
import threading
import time
from typing import Any, Sequence

from iscm_ros.interface import FLOAT_TOPICS, JOINT_STATES_TOPIC, STATE_QOS_DEPTH

#: CDR: 4-byte encapsulation header, then header.stamp (int32 sec, uint32 nanosec).
_STAMP = struct.Struct('<iI')
_STAMP_OFFSET = 4


class Recorder:
    """Subscriptions to joint_states and ``float_topics`` in this process, own context."""

    def __init__(self, domain_id: int, float_topics: Sequence[str] = FLOAT_TOPICS,
                 typed: bool = False) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node('iscm_bench_recorder', context=self.context)
        qos = QoSProfile(depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        self.recording = True
        self.typed = typed
        #: (receipt ns, CDR bytes) when raw, (receipt ns, stamp ns) when typed.
        self.joint_states: list[tuple[int, Any]] = []
        self.topics = (JOINT_STATES_TOPIC,) + tuple(float_topics)
        self.counts = [0] * len(self.topics)
        clock = time.time_ns

        def joint_state(data: bytes) -> None:
            if self.recording:
                self.joint_states.append((clock(), data))
                self.counts[0] += 1

        def typed_joint_state(message: JointState) -> None:
            if self.recording:
                stamp = message.header.stamp
                self.joint_states.append((clock(), stamp.sec * 1_000_000_000 + stamp.nanosec))
                self.counts[0] += 1

        self.node.create_subscription(JointState, JOINT_STATES_TOPIC,
                                      typed_joint_state if typed else joint_state, qos,
                                      raw=not typed)
        for index, topic in enumerate(float_topics, start=1):
            def count(message: Any, index: int = index) -> None:
                if self.recording:
                    self.counts[index] += 1
            self.node.create_subscription(Float64, topic, count, qos, raw=not typed)
        try:
            from rclpy.experimental import EventsExecutor
            self.executor = EventsExecutor(context=self.context)
        except ImportError:  # older rclpy
            from rclpy.executors import SingleThreadedExecutor
            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        # Bounded slices on a future that never completes: the callbacks run from C++
        # without a return to Python each (rclpy 7.1's unbounded spin() busy-spins).
        from rclpy.task import Future
        never = Future()
        while self._running and self.context.ok():
            self.executor.spin_until_future_complete(never, timeout_sec=0.05)

    def restart(self) -> None:
        """Forget everything received so far and record afresh."""
        self.recording = False
        self.joint_states = []
        self.counts = [0] * len(self.topics)
        self.recording = True

    def stop(self) -> tuple[list[tuple[int, int]], list[int]]:
        """Stop recording; return the JointState (receipt, stamp) pairs [ns], topic counts."""
        self.recording = False
        if self.typed:
            return self.joint_states, list(self.counts)
        return [(receipt, stamp_of(data)) for receipt, data in self.joint_states], \
            list(self.counts)

    def check(self) -> None:
        """Raise unless the raw stamp reading agrees with rclpy (nothing to check typed)."""
        if not self.typed and self.joint_states:
            check_stamp_offset(self.joint_states[0][1])

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


def stamp_of(data: bytes) -> int:
    """Return header.stamp [ns] of a CDR-serialised JointState."""
    sec, nanosec = _STAMP.unpack_from(data, _STAMP_OFFSET)
    return sec * 1_000_000_000 + nanosec


def check_stamp_offset(data: bytes) -> None:
    """Raise unless :func:`stamp_of` agrees with a full deserialisation."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    stamp = deserialize_message(data, JointState).header.stamp
    if stamp.sec * 1_000_000_000 + stamp.nanosec != stamp_of(data):
        raise RuntimeError('JointState stamp is not at the expected CDR offset')

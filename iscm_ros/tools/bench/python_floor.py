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
The Python reference publishers: what ``floor.c`` does, through rclpy, and nothing more.

``python -m iscm_ros.tools.bench.python_floor RATE_HZ DEPTH JOINT_STATES_TOPIC
NAME,NAME,... FLOAT_TOPIC...`` (floor.c's arguments) publishes the same messages with the
same QoS on a ``time.sleep`` deadline loop, pre-serialised by :mod:`iscm_ros.node.cdr`
through the publisher handle, as the nodes publish: no executor, no timer, no solve, no
parameters.  It is the least any rclpy node publishing these topics costs on this
machine, so the bench can tell how much of a node's distance to the C floor is rclpy's.

With ``--relay`` first it is the least a driven rclpy node does instead: the
EventsExecutor takes each ``drive_joint_states`` message raw (the drive subscription's
QoS), and the same messages go out stamped with its stamp; RATE_HZ is then unused.
"""

from __future__ import annotations

import math
import signal
import struct
import sys
import time
from typing import Any, Optional

from iscm_ros.interface import DRIVE_TOPIC
from iscm_ros.node.cdr import joint_state_packer, pack_float64
from iscm_ros.node.drive_input import DRIVE_QOS
from iscm_ros.node.state_publisher import bytes_publisher
from iscm_ros.tools.bench.pacing import paced
import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

USAGE = ('usage: python_floor [--relay] RATE_HZ DEPTH JOINT_STATES_TOPIC NAME,NAME,... '
         'FLOAT_TOPIC...')
_STAMP = struct.Struct('<iI')  # after the 4-byte encapsulation of a JointState


class StatePublishers:
    """The JointState and Float64 publishers of one tick, pre-serialised."""

    def __init__(self, node: Node, depth: int, joint_states_topic: str, names: list[str],
                 float_topics: list[str]) -> None:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        self._joint_state = bytes_publisher(node.create_publisher(JointState,
                                                                  joint_states_topic, qos))
        self._floats = [bytes_publisher(node.create_publisher(Float64, topic, qos))
                        for topic in float_topics]
        self._pack = joint_state_packer('', names)
        self._count = len(names)

    def publish(self, sec: int, nanosec: int, value: float) -> None:
        """Publish every topic: each joint and each Float64 at ``value``."""
        self._joint_state(self._pack(sec, nanosec, (value,) * self._count,
                                     (value,) * self._count))
        for publish in self._floats:
            publish(pack_float64(value))


def _publish_on_a_loop(publishers: StatePublishers, rate: float, stop: list[Any]) -> None:
    tick = 0
    for _ in paced(1.0 / rate, lambda: not stop):  # late by a period: skip, as floor.c does
        sec, nanosec = divmod(time.time_ns(), 1_000_000_000)
        # Some motion, so that no two messages are alike (as in floor.c).
        publishers.publish(sec, nanosec, math.sin(1e-3 * tick))
        tick += 1


def _relay(node: Node, publishers: StatePublishers, stop: list[Any]) -> None:
    def relay(data: bytes) -> None:
        sec, nanosec = _STAMP.unpack_from(data, 4)
        publishers.publish(sec, nanosec, 0.5)

    node.create_subscription(JointState, DRIVE_TOPIC, relay, DRIVE_QOS, raw=True)
    executor = EventsExecutor()
    executor.add_node(node)
    while not stop:
        executor.spin_once(timeout_sec=0.2)
    executor.shutdown()


def main(argv: Optional[list[str]] = None) -> int:
    """Publish until SIGINT/SIGTERM; 0, or 1 with one line on bad arguments."""
    args = list(sys.argv[1:] if argv is None else argv)
    relay = args[:1] == ['--relay']
    try:
        rate, depth = float(args[relay]), int(args[relay + 1])
        joint_states_topic, names = args[relay + 2], args[relay + 3].split(',')
        float_topics = args[relay + 4:]
        if not (rate > 0.0 and math.isfinite(rate)) or depth < 1:
            raise ValueError
    except (IndexError, ValueError):
        print(f'python_floor: {" ".join(args)!r}: need RATE_HZ > 0 and DEPTH >= 1; {USAGE}',
              file=sys.stderr)
        return 1
    stop: list[Any] = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('iscm_bench_python_floor')
    publishers = StatePublishers(node, depth, joint_states_topic, names, float_topics)
    if relay:
        _relay(node, publishers, stop)
    else:
        _publish_on_a_loop(publishers, rate, stop)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())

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
The drive section: input-stamp -> output-receipt latency of a node driven by JointState.

The bench publishes a JointState on ``drive_joint_states``
(:data:`iscm_ros.interface.DRIVE_TOPIC`) at the first rate of the run
(1 kHz by default) from its own thread -- the crank joint rocking as
``1 + 0.5 sin(2 pi t)`` rad, with its velocity, each message stamped with the system
time just before it is published -- and records the node's seven state topics as the
node sections do (raw subscriptions).  The node publishes once per accepted input,
stamped with the input's stamp, so the JointState latency (receipt - stamp) is input
stamp -> output receipt.  Runs: the drive baseline (``baseline --drive``: a
straightforward subscribe-solve-publish rclpy node), then iscm_node with
``drive.mode:=joint_state`` per executor, then rclpy's floor for it
(:mod:`.python_floor` ``--relay``: take raw, publish the seven messages with the stamp,
nothing else).  Outputs whose stamps are not among the input
stamps sent mean the node is not following the input: that run is an error.
"""

from __future__ import annotations

from functools import partial
import math
import threading
import time
from typing import Any, Callable

from iscm_ros.interface import DEFAULT_JOINT_NAMES, DRIVE_TOPIC, STATE_QOS_DEPTH
from iscm_ros.tools.bench.files import python_floor_command
from iscm_ros.tools.bench.node_run import measure_node, measure_process, Runs
from iscm_ros.tools.bench.pacing import paced
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import make_row, node_errors, node_rows, Row

#: The crank angle the feed sends [rad]: CENTRE + AMPLITUDE sin(2 pi FREQUENCY t).
CENTRE, AMPLITUDE, FREQUENCY = 1.0, 0.5, 1.0
#: Outputs of a window that must carry an input stamp (the rest: the node's own clock).
MIN_MATCHED_FRACTION = 0.99
#: The run of rclpy's floor for a driven node, and its subject in the table.
RELAY = 'floor_python'
RELAY_SUBJECT = 'floor (Python, rclpy, relay)'


class JointStateFeed:
    """Publishes the crank angle as a JointState at ``rate`` from a thread; keeps stamps."""

    def __init__(self, node: Any, rate: float, joint: str = DEFAULT_JOINT_NAMES[0]) -> None:
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState

        self._publish = node.create_publisher(
            JointState, DRIVE_TOPIC,
            QoSProfile(depth=STATE_QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)).publish
        self._message = JointState(name=[joint])
        self._period = 1.0 / rate
        #: Every stamp sent [ns].
        self.sent: set[int] = set()
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        message, publish, omega = self._message, self._publish, 2.0 * math.pi * FREQUENCY
        start = time.time_ns()
        for _ in paced(self._period, lambda: self._running):
            stamp = time.time_ns()
            phase = omega * (stamp - start) * 1e-9
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp,
                                                                            1_000_000_000)
            message.position = [CENTRE + AMPLITUDE * math.sin(phase)]
            message.velocity = [AMPLITUDE * omega * math.cos(phase)]
            publish(message)
            self.sent.add(stamp)

    def close(self) -> None:
        """Stop publishing."""
        self._running = False
        self._thread.join(timeout=5.0)


def drive_targets(rate: float) -> dict[str, tuple[str, Callable[[dict, dict], float], float]]:
    """Issue 11's drive targets at 1 kHz: latency p99 and CPU against the drive baseline."""
    if rate != 1000.0:
        return {}
    return {
        'latency_p99_ms': ('<= 0.5 ms', lambda r, b: r['latency_p99_ms'], 0.5),
        'cpu_cores': ('<= 0.35 x baseline', lambda r, b: r['cpu_cores'] / b['cpu_cores'],
                      0.35),
    }


def measure_drive(settings: dict[str, Any]) -> dict[str, Any]:
    """Run the drive baseline, then iscm_node in joint_state mode per executor."""
    rate = settings['rates'][0]
    runs = Runs()
    commands = [('baseline', settings['baseline_command'] + ['--drive'], None)]
    commands += [('iscm_node', settings['node_command'], executor)
                 for executor in settings['executors']]
    commands.append((RELAY, python_floor_command(rate, relay=True), None))
    feed = partial(JointStateFeed, rate=rate)
    for name, command, executor in commands:
        if name == RELAY:
            result = measure_process(command, rate, settings['duration'], settings['warmup'],
                                     avoid_domains=runs.used, feed=feed)
        else:
            result = measure_node(
                command, settings['params_file'], rate, settings['duration'],
                settings['warmup'], executor=executor, avoid_domains=runs.used,
                extra_args=['-p', 'drive.mode:=joint_state',
                            '-p', f'drive.joint:={DEFAULT_JOINT_NAMES[0]}'], feed=feed)
        runs.keep(result, name, rate, executor)
        if 'error' not in result and result['matched_fraction'] < MIN_MATCHED_FRACTION:
            result['error'] = (f'{100.0 * (1.0 - result["matched_fraction"]):.1f} % of its '
                               'JointStates carry no input stamp: it does not follow '
                               'its drive input')
    return {'rate': rate, 'nodes': runs.nodes}


def drive_rows(data: dict[str, Any]) -> list[Row]:
    """Return the node rows of the drive runs, with the drive targets, and the input rate."""
    nodes = data['nodes']
    rows = node_rows(nodes, drive_targets)
    per_run = len(rows) // max(1, len(nodes))  # node_rows: the same figures per run, in order
    out = []
    for index, run in enumerate(nodes):
        chunk = rows[index * per_run:(index + 1) * per_run]
        for row in chunk:
            row['section'] = 'drive ' + row['section']
            if run['node'] == RELAY:
                row['subject'] = RELAY_SUBJECT
        value = run.get('input_rate_hz', math.nan)
        out += chunk + [make_row(chunk[0]['section'], chunk[0]['subject'],
                                 'input rate sent by the bench', 'input_rate_hz', value, 'Hz',
                                 f'{value:.1f}')]
    return out


def drive_errors(data: dict[str, Any]) -> list[str]:
    """One line per drive run that could not be measured (or did not follow)."""
    return node_errors(data['nodes'])


SECTION = Section('drive', measure_drive, drive_rows, drive_errors, order=50)

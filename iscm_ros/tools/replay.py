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
iscm-replay: play a recorded joint (CSV or MCAP) into ``drive_joint_states`` as JointState.

Usage::

    iscm-replay FILE [--joint NAME] [--rate-scale S] [--loop] [--wait-subscribers SECONDS]
                [--ros-args ...]

``FILE`` has the header ``time,<position>`` and one row per sample: the time [s], strictly
increasing, and the joint's position in SI (m for a prismatic joint such as a damper
potentiometer's strut, rad for a revolute one), e.g. ``config/macpherson_damper_bump.csv``.
An MCAP file (``iscm-record``, ``--mcap`` of the offline tools, ``ros2 bag``) plays the
same way: its JointState channel naming the joint, or the strut's ``strut_length``
channel (:mod:`iscm_ros.tools.mcap_recording`).
Each row becomes one JointState with ``name = [NAME]`` (default ``strut_joint``, the strut
of macpherson_node), ``position = [value]`` and no velocity (the driven node estimates it),
published at its recorded time after the start, divided by ``--rate-scale``.

Stamps: ``header.stamp`` = the node clock at the start + the row's offset (row time - first
row time) / rate scale, exact to the nanosecond whatever the publishing jitter, so the
driven node's estimator sees the recorded spacing.  ``--loop`` repeats the recording until
Ctrl-C, each pass one period later (period = the recording's span + its mean spacing, so a
recording that ends where it starts loops without a seam).  A row that is late (a busy
machine) is published at once, with its scheduled stamp.

Before the first row the player waits up to ``--wait-subscribers`` seconds (default 10; 0:
not at all) for a subscriber, so a node started at the same time misses nothing.  The topic
is relative: namespaces and ``-r drive_joint_states:=...`` apply.  The player ends once
every subscriber has acknowledged every row (at most 5 s: reliable delivery needs the
writer alive until then) with one summary line on stdout.  Bad input: one
``iscm-replay: error: ...`` line, exit status 2.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import sys
import time
from typing import Any, Optional, Sequence, Union

from iscm_ros.interface import DRIVE_TOPIC, MACPHERSON_JOINT_NAMES, STRUT_INDEX
from iscm_ros.node.shutdown import ros_session, STOP
from iscm_ros.tools.cli import EXIT_OK, EXIT_USAGE, one_line, OneLineParser, UsageError
from iscm_ros.tools.mcap_recording import load_recording
from iscm_ros.tools.recording import Recording, RecordingError, replay_rows

PROG = 'iscm-replay'
#: The joint a recording drives unless ``--joint`` says otherwise: macpherson_node's strut.
DEFAULT_JOINT = MACPHERSON_JOINT_NAMES[STRUT_INDEX]
#: History depth of the replay's publisher (reliable, volatile: rclpy's default profile).
QOS_DEPTH = 10
DEFAULT_WAIT_S = 10.0
#: At the end, how long the player waits at most for its rows to be acknowledged [s].
ACK_TIMEOUT_S = 5.0
#: History of a driven node's subscription that loses no row: a second of rows at 200 Hz.
LOSSLESS_DEPTH = 200


def lossless_drive_overrides(namespace: str = '') -> dict[str, Union[str, int]]:
    """
    Return the parameters that make a driven node's drive subscription lose no row.

    Reliable, ``LOSSLESS_DEPTH`` deep, through rclpy's QoS overrides of the topic resolved
    in ``namespace``.  The node's default, depth 1 best effort, is the flood policy (the
    newest sample wins) and drops the odd row of a replay on a busy machine.
    """
    topic = '/' + '/'.join(part for part in (namespace.strip('/'), DRIVE_TOPIC) if part)
    prefix = f'qos_overrides.{topic}.subscription.'
    return {prefix + 'reliability': 'reliable', prefix + 'depth': LOSSLESS_DEPTH}


@dataclass
class ReplaySummary:
    """What a replay did: rows published, full passes, how late the latest row was."""

    rows: int = 0
    passes: int = 0
    max_late_s: float = 0.0
    elapsed_s: float = 0.0

    def line(self, path: str) -> str:
        """Return the one-line summary printed at the end."""
        rate = self.rows / self.elapsed_s if self.elapsed_s > 0.0 else math.nan
        return (f'{PROG}: published {self.rows} rows of {path} ({self.passes} full '
                f'pass(es)) in {self.elapsed_s:.3f} s, {rate:.1f} rows/s; latest row '
                f'{self.max_late_s * 1e3:.3f} ms late')


# --- command line -----------------------------------------------------------------------------
def _positive(name: str, maximum: float = math.inf):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{name} = {text!r}: must be a number') from None
        if not 0.0 < value <= maximum:
            raise argparse.ArgumentTypeError(f'{name} = {text!r}: must be > 0'
                                             + (f' and <= {maximum:g}' if maximum < math.inf
                                                else ' and finite'))
        return value
    return parse


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'--wait-subscribers = {text!r}: must be a number') from None
    if not 0.0 <= value < math.inf:
        raise argparse.ArgumentTypeError(f'--wait-subscribers = {text!r}: must be >= 0 s')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``iscm-replay``; its errors raise UsageError."""
    parser = OneLineParser(prog=PROG, description='Play a recorded joint (CSV '
                           f'time,<position>) into {DRIVE_TOPIC} as sensor_msgs/JointState.')
    parser.add_argument('file', metavar='FILE', help='the recording: CSV time,<position> (SI) '
                        'or an MCAP file')
    parser.add_argument('--joint', default=DEFAULT_JOINT,
                        help=f'JointState name of the recorded joint (default {DEFAULT_JOINT}, '
                             "macpherson_node's strut)")
    parser.add_argument('--rate-scale', type=_positive('--rate-scale', 1e6), default=1.0,
                        metavar='S', help='play S times as fast as recorded (default 1)')
    parser.add_argument('--loop', action='store_true', help='repeat until Ctrl-C')
    parser.add_argument('--wait-subscribers', type=_non_negative, default=DEFAULT_WAIT_S,
                        metavar='SECONDS', help='wait this long at most for a subscriber '
                        f'before the first row (default {DEFAULT_WAIT_S:g}; 0: do not wait)')
    return parser


def _wait_for_subscriber(publisher: Any, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while publisher.get_subscription_count() == 0:
        if time.monotonic() >= deadline or not STOP.sleep(0.02):
            return False
    return True


def play(publisher: Any, clock: Any, recording: Recording, joint: str, rate_scale: float,
         loop: bool, summary: ReplaySummary) -> None:
    """
    Publish the rows of ``recording`` on ``publisher`` at their times; fill ``summary``.

    A stop request (:data:`~iscm_ros.node.shutdown.STOP`) ends the replay between two rows.
    """
    from sensor_msgs.msg import JointState

    message = JointState()
    message.name = [joint]
    stamp = message.header.stamp
    start_stamp_ns = clock.now().nanoseconds
    start_ns = time.monotonic_ns()
    rows_per_pass = recording.times.size
    for offset_ns, position in replay_rows(recording, rate_scale, loop):
        delay_ns = start_ns + offset_ns - time.monotonic_ns()
        if delay_ns > 0:
            if not STOP.sleep(delay_ns * 1e-9):
                return
        elif STOP.requested:
            return
        else:
            summary.max_late_s = max(summary.max_late_s, -delay_ns * 1e-9)
        stamp.sec, stamp.nanosec = divmod(start_stamp_ns + offset_ns, 1_000_000_000)
        message.position = [position]
        publisher.publish(message)
        summary.rows += 1
        summary.passes = summary.rows // rows_per_pass
        summary.elapsed_s = (time.monotonic_ns() - start_ns) * 1e-9


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``iscm-replay``: 0 when played (or stopped by Ctrl-C), 2 on bad input."""
    with STOP.handling():
        import rclpy
        from rclpy.duration import Duration
        from rclpy.utilities import remove_ros_args

        argv = list(sys.argv if argv is None else [PROG] + list(argv))
        try:
            args = build_parser().parse_args(remove_ros_args(argv)[1:])
            if not args.joint.strip():
                raise UsageError(f'--joint = {args.joint!r}: must not be blank')
            recording = load_recording(args.file, args.joint)
        except (UsageError, RecordingError) as error:
            print(f'{PROG}: error: {one_line(error)}', file=sys.stderr)
            return EXIT_USAGE
        # Only STOP ends the replay; the session ends the context after it (node first).
        with ros_session(rclpy, argv) as session:
            STOP.checkpoint()  # stopped before the node exists: nothing to finish
            node = session.add_node(rclpy.create_node('iscm_replay'))
            _replay(node, args, recording, Duration(seconds=ACK_TIMEOUT_S))
    return EXIT_OK


def _replay(node: Any, args: argparse.Namespace, recording: Recording, ack_timeout: Any) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState

    publisher = node.create_publisher(
        JointState, DRIVE_TOPIC,
        QoSProfile(depth=QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE))
    summary = ReplaySummary()
    node.get_logger().info(f'{recording.times.size} rows of {args.file} to '
                           f'{publisher.topic_name}{" in a loop" if args.loop else ""}')
    if args.wait_subscribers > 0.0 and not _wait_for_subscriber(
            publisher, args.wait_subscribers) and not STOP.requested:
        node.get_logger().warning(f'no subscriber on {publisher.topic_name} after '
                                  f'{args.wait_subscribers:g} s: playing anyway')
    play(publisher, node.get_clock(), recording, args.joint, args.rate_scale, args.loop,
         summary)
    # Reliable delivery needs the writer: leave once every subscriber has every row (a
    # stop request, e.g. Ctrl-C, ends a replay at once: a looping one always).
    if not STOP.requested and not publisher.wait_for_all_acked(ack_timeout):
        node.get_logger().warning(f'not every row acknowledged after {ACK_TIMEOUT_S:g} s')
    print(summary.line(args.file), flush=True)


if __name__ == '__main__':
    sys.exit(main())

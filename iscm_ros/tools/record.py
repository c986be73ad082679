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
iscm-record: record the package's topics into an MCAP file, as rosbag2 writes it.

Usage::

    iscm-record [-o RUN.mcap] [--namespace NS] [--topics T ...] [--duration S]
                [--ros-args ...]

By default every topic the package's nodes publish in ``NS`` (iscm_node's and
macpherson_node's state topics, their markers, /diagnostics, and their drive input
``drive_joint_states``) is recorded as it appears; ``--topics`` names the topics instead
(relative names are taken in ``NS``).
Each topic is subscribed raw (the CDR bytes as received, nothing deserialised, taken every
2 ms without an executor) with a QoS its publishers match (reliable / transient local when
every publisher offers it) and a deep history, and written by
:class:`iscm_ros.tools.mcap_format.McapWriter`: the ``ros2`` profile, ``ros2msg`` schemas
with the complete definitions, ``cdr`` channels with the publishers' QoS, log time = received
by the middleware, publish time = the sender's source timestamp, sequence = the publisher's
sequence number (a gap in it is a lost message).

Ctrl-C, SIGTERM or ``--duration`` ends the recording and closes the file (summary and
index); a killed recorder leaves the chunks written so far readable.  On a terminal a
progress line (messages, MB, topics) is refreshed once a second; the end prints one
summary line on stdout.  Bad input: one ``iscm-record: error: ...`` line, exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
import time
from typing import Any, Optional, Sequence

from iscm_ros.interface import (DIAGNOSTICS_TOPIC, DRIVE_TOPIC, MACPHERSON_FLOAT_TOPICS,
                                MARKERS_TOPIC, STATE_TOPICS)
from iscm_ros.node.shutdown import ros_session, STOP
from iscm_ros.tools.cli import EXIT_FAILURE, EXIT_OK, EXIT_USAGE, one_line, OneLineParser
from iscm_ros.tools.cli import UsageError
from iscm_ros.tools.mcap_format import McapError, McapWriter, profile_of

PROG = 'iscm-record'
DEFAULT_OUTPUT = 'iscm_run.mcap'
#: The topics the package's nodes publish, relative to their namespace (and /diagnostics),
#: and their drive input (what iscm-replay publishes).
PACKAGE_TOPICS = tuple(dict.fromkeys(STATE_TOPICS + MACPHERSON_FLOAT_TOPICS
                                     + (MARKERS_TOPIC, DIAGNOSTICS_TOPIC, DRIVE_TOPIC)))
#: History of each raw subscription: 2 s of a 1 kHz topic.
DEPTH = 2000
#: How often the recorder takes what its subscriptions hold [s] (DEPTH covers 2 s of it).
POLL_PERIOD_S = 0.002
#: How often the recorder looks for newly published topics [s].
DISCOVERY_PERIOD_S = 0.25


def resolve(namespace: str, topic: str) -> str:
    """Return ``topic`` resolved in ``namespace`` (an absolute topic stays as it is)."""
    if topic.startswith('/'):
        return topic
    return '/' + '/'.join(part for part in (namespace.strip('/'), topic) if part)


def _duration(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'--duration = {text!r}: must be a number') from None
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f'--duration = {text!r}: must be > 0 s and finite')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``iscm-record``; its errors raise UsageError."""
    parser = OneLineParser(prog=PROG, description='Record the package topics into an MCAP '
                           'file (ros2 profile, as rosbag2 writes it).')
    parser.add_argument('-o', '--output', default=DEFAULT_OUTPUT, metavar='RUN.mcap',
                        help=f'the MCAP file to write (default {DEFAULT_OUTPUT})')
    parser.add_argument('--namespace', default='', metavar='NS',
                        help='namespace of the nodes (default: the root)')
    parser.add_argument('--topics', nargs='+', metavar='T',
                        help='record these topics (relative ones in NS) instead of the '
                             "package's")
    parser.add_argument('--duration', type=_duration, metavar='S',
                        help='stop after S seconds (default: at Ctrl-C)')
    return parser


def message_class(type_name: str) -> Any:
    """Return the Python class of ``pkg/msg/Type``."""
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class Recorder:
    """
    The recording: subscriptions found by discovery, each drained into its channel.

    Messages are taken straight from the subscriptions (``take_message``, raw, with the
    middleware's message info) by :meth:`drain`, not through an executor: rclpy's
    executors cost about 0.3 ms of a core per message, a 1 kHz node's seven topics more than
    a core; a take costs a few microseconds.
    """

    def __init__(self, node: Any, stream: Any, writer: McapWriter,
                 topics: Sequence[str]) -> None:
        self.node = node
        self.stream = stream
        self.writer = writer
        self.wanted = list(topics)
        self.subscriptions: dict[str, tuple[Any, int]] = {}

    def discover(self) -> None:
        """Subscribe to each wanted topic that has a publisher now and no subscription yet."""
        types = dict(self.node.get_topic_names_and_types())
        for topic in self.wanted:
            if topic in self.subscriptions or topic not in types:
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = types[topic][0]
            offered = [info.qos_profile for info in publishers]
            channel = self.writer.add_channel(topic, type_name,
                                              [profile_of(qos) for qos in offered])
            subscription = self.node.create_subscription(
                message_class(type_name), topic, _never_called, _matching_qos(offered),
                raw=True)
            self.subscriptions[topic] = (subscription, channel)

    def drain(self) -> int:
        """Write every message waiting in the subscriptions; return how many."""
        write = self.writer.write
        taken = 0
        for subscription, channel in self.subscriptions.values():
            handle = subscription.handle
            with handle:
                while True:
                    result = handle.take_message(subscription.msg_type, True)
                    if result is None:
                        break
                    data, info = result
                    # log time: when the middleware received it; publish: the sender's
                    # source timestamp (rosbag2's recv and send timestamps); sequence: the
                    # publisher's, so a reader sees a lost message as a gap.
                    write(channel, data, info['received_timestamp'] or time.time_ns(),
                          info['source_timestamp'], info['publication_sequence_number'])
                    taken += 1
        return taken

    def progress(self) -> str:
        """Return the progress line: messages, MB, topics."""
        return (f'{PROG}: {self.writer.messages} messages, {self.writer.bytes / 1e6:.2f} MB, '
                f'{len(self.subscriptions)}/{len(self.wanted)} topics')


def _never_called(_: Any) -> None:  # pragma: no cover - the recorder takes, never spins
    raise AssertionError('iscm-record takes its messages; no executor calls back')


def _matching_qos(offered: Sequence[Any]) -> Any:
    """Return a subscription QoS every offered profile matches, as rosbag2 adapts it."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    reliable = all(qos.reliability == ReliabilityPolicy.RELIABLE for qos in offered)
    latched = all(qos.durability == DurabilityPolicy.TRANSIENT_LOCAL for qos in offered)
    return QoSProfile(
        depth=DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                    else DurabilityPolicy.VOLATILE))


def record(recorder: Recorder, duration: Optional[float], progress: bool) -> None:
    """Drain every POLL_PERIOD_S until ``duration`` passes or a stop arrives; print progress."""
    start = time.monotonic()
    next_discovery = next_progress = start
    while not STOP.requested:
        now = time.monotonic()
        if duration is not None and now - start >= duration:
            recorder.drain()
            return
        if now >= next_discovery:
            recorder.discover()
            next_discovery = now + DISCOVERY_PERIOD_S
        if now >= next_progress:
            # Once a second the file gets what its buffer holds: a killed recorder's file
            # keeps every chunk closed a second before.
            recorder.stream.flush()
            if progress:
                print('\r' + recorder.progress(), end='', file=sys.stderr, flush=True)
            next_progress = now + 1.0
        recorder.drain()
        time.sleep(POLL_PERIOD_S)
    recorder.drain()


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``iscm-record``: 0 when recorded or stopped, 2 on bad input, 1 on failure."""
    with STOP.handling():
        import rclpy
        from rclpy.utilities import remove_ros_args

        argv = list(sys.argv if argv is None else [PROG] + list(argv))
        try:
            args = build_parser().parse_args(remove_ros_args(argv)[1:])
            stream = open(args.output, 'wb')
        except UsageError as error:
            print(f'{PROG}: error: {one_line(error)}', file=sys.stderr)
            return EXIT_USAGE
        except OSError as error:
            print(f'{PROG}: error: -o {args.output!r}: cannot write ({error.strerror})',
                  file=sys.stderr)
            return EXIT_USAGE
        topics = [resolve(args.namespace, topic) for topic in (args.topics or PACKAGE_TOPICS)]
        with stream, ros_session(rclpy, argv) as session:
            node = session.add_node(rclpy.create_node('iscm_record'))
            return _record(node, stream, topics, args)


def _record(node: Any, stream: Any, topics: list[str], args: Any) -> int:
    """Record until ``--duration`` or a stop request; always close the file (summary, index)."""
    writer = McapWriter(stream)
    recorder = Recorder(node, stream, writer, topics)
    status = EXIT_OK
    started = time.monotonic()
    node.get_logger().info(f'recording {len(topics)} topics to {args.output} (Ctrl-C to stop)')
    try:
        record(recorder, args.duration, sys.stderr.isatty())
    except McapError as error:
        print(f'{PROG}: error: {one_line(error)}', file=sys.stderr)
        status = EXIT_FAILURE
    finally:
        with STOP.deferred():
            writer.close()
            stream.flush()
            if sys.stderr.isatty():
                print(file=sys.stderr)
            print(f'{recorder.progress()} in {time.monotonic() - started:.1f} s -> '
                  f'{args.output}', flush=True)
    return status


if __name__ == '__main__':
    sys.exit(main())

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
iscm-monitor: a live terminal view of what iscm_node publishes.

Subscribes to ``NS/joint_states`` and the six Float64 topics of the node
and shows the state with SI units (and degrees, rpm or millimetres in
brackets), each topic's receive rate and the last JointState stamp,
refreshed about 5 times a second.  On a terminal the view redraws in
place; when stdout is not a TTY each refresh prints a plain-text block.

One *sample* is the seven values of one tick: the crank angle and velocity
from the JointState and the six Float64 values.  They are matched by the
DDS publication sequence number (every publisher of the node publishes
once per tick, so the numbers agree), and checked by value: JointState
position/velocity [1] and [2] must equal slider_angle,
slider_angular_velocity, coupler_length and coupler_velocity exactly.
Where the middleware gives no sequence numbers, or they do not line up (in
``drive.mode: joint_state`` the velocity and acceleration topics start one
and two samples after the others, docs/drives.md), the match is by value,
the accelerations by the nearest receive time.

Exit status: 0 on Ctrl-C or SIGTERM and after ``--once``; 1 if nothing
arrives within ``--timeout`` seconds; 2 for bad arguments.
"""

from __future__ import annotations

import argparse
from collections import deque
import math
import os
import sys
import time
from typing import Any, Deque, Optional, Sequence, TextIO

from iscm_ros.interface import (FLOAT_TOPICS, JOINT_POSITION_FIELDS, JOINT_STATES_TOPIC,
                                JOINT_VELOCITY_FIELDS, STATE_TOPICS, UNITS)
from iscm_ros.node.shutdown import ros_session, STOP, StopRequest
import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: Display order of the seven values of a sample (and crank_velocity).
FIELDS = ('crank_angle', 'crank_velocity', 'slider_angle', 'slider_angular_velocity',
          'slider_angular_acceleration', 'coupler_length', 'coupler_velocity',
          'coupler_acceleration')
#: Float64 topic -> (JointState array, index) that carries the same value.
SHARED_WITH_JOINT_STATE = {
    field: (array, index)
    for array, fields in (('position', JOINT_POSITION_FIELDS), ('velocity', JOINT_VELOCITY_FIELDS))
    for index, field in enumerate(fields) if field in FLOAT_TOPICS}
HISTORY = 256
RATE_WINDOW = 2.0
#: Values of rmw's "sequence numbers unsupported" (rclpy gives None or UINT64_MAX).
_UNSUPPORTED_SEQUENCE = (None, 0, 2 ** 64 - 1)


def topic_names(namespace: str) -> dict[str, str]:
    """Absolute names of the seven topics under ``namespace`` ('' or '/' is the root)."""
    prefix = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return {topic: f'{prefix}/{topic}' for topic in STATE_TOPICS}


class Received:
    """A message value as it arrived: sequence number, value, receive time."""

    __slots__ = ('sequence', 'value', 'time')

    def __init__(self, sequence: Optional[int], value: Any, received: float) -> None:
        self.sequence = sequence
        self.value = value
        self.time = received


class JointValues:
    """What the monitor keeps of one JointState."""

    __slots__ = ('stamp_ns', 'names', 'position', 'velocity')

    def __init__(self, stamp_ns: int, names: Sequence[str], position: Sequence[float],
                 velocity: Sequence[float]) -> None:
        self.stamp_ns = stamp_ns
        self.names = tuple(names)
        self.position = tuple(position)
        self.velocity = tuple(velocity)


class Sample:
    """The seven values of one tick (plus the stamp) and how they were matched."""

    def __init__(self, stamp_ns: int, values: dict[str, float], matched: str,
                 sequence: Optional[int] = None) -> None:
        self.stamp_ns = stamp_ns
        self.values = values
        #: 'sequence' (sequence number and values agree), 'value' or 'latest' (unmatched).
        self.matched = matched
        self.sequence = sequence


class Track:
    """The recent messages of one topic and its receive rate."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.history: Deque[Received] = deque(maxlen=HISTORY)
        self.count = 0
        self._times: Deque[float] = deque()

    def add(self, sequence: Optional[int], value: Any, received: float) -> None:
        self.history.append(Received(sequence, value, received))
        self.count += 1
        times = self._times
        times.append(received)
        while times and times[0] <= received - RATE_WINDOW:
            times.popleft()

    def rate(self, now: float) -> float:
        """Messages per second over the last :data:`RATE_WINDOW` seconds."""
        times = [t for t in self._times if t > now - RATE_WINDOW]
        if len(times) < 2:
            return 0.0
        intervals = len(times) - 1
        span = times[-1] - times[0]
        # Past one mean period of silence, the silence counts (the rate decays to 0).
        return intervals / max(span, now - times[0] - span / intervals)

    def last_age(self, now: float) -> float:
        return now - self.history[-1].time if self.history else math.inf


class MonitorState:
    """Everything received, and the matching of samples; no ROS in here."""

    def __init__(self) -> None:
        self.joint_states = Track(JOINT_STATES_TOPIC)
        self.floats = {topic: Track(topic) for topic in FLOAT_TOPICS}

    @property
    def tracks(self) -> list[Track]:
        return [self.joint_states] + [self.floats[topic] for topic in FLOAT_TOPICS]

    @property
    def anything(self) -> bool:
        """Tell whether any message arrived yet."""
        return any(track.count for track in self.tracks)

    def add_joint_state(self, values: JointValues, sequence: Optional[int],
                        received: float) -> None:
        self.joint_states.add(_sequence(sequence), values, received)

    def add_float(self, topic: str, value: float, sequence: Optional[int],
                  received: float) -> None:
        self.floats[topic].add(_sequence(sequence), value, received)

    @staticmethod
    def _crank(joint: JointValues) -> dict[str, float]:
        return {'crank_angle': joint.position[0] if joint.position else math.nan,
                'crank_velocity': joint.velocity[0] if joint.velocity else math.nan}

    @staticmethod
    def _agrees(joint: JointValues, topic: str, value: float) -> bool:
        array, index = SHARED_WITH_JOINT_STATE[topic]
        values = getattr(joint, array)
        return len(values) > index and values[index] == value

    def matched_sample(self) -> Optional[Sample]:
        """Return the newest sample whose seven values belong to one tick, or None."""
        joints = list(self.joint_states.history)
        if not joints:
            return None
        by_sequence = {topic: {entry.sequence: entry.value for entry in track.history
                               if entry.sequence is not None}
                       for topic, track in self.floats.items()}
        for entry in reversed(joints):
            if entry.sequence is None:
                continue
            joint = entry.value
            values = self._crank(joint)
            for topic in FLOAT_TOPICS:
                value = by_sequence[topic].get(entry.sequence)
                if value is None or (topic in SHARED_WITH_JOINT_STATE
                                     and not self._agrees(joint, topic, value)):
                    break
                values[topic] = value
            else:
                return Sample(joint.stamp_ns, values, 'sequence', entry.sequence)
        # No tick complete by sequence: the topics' numbers are offset (a joint_state drive
        # publishes its velocity and acceleration topics from its 2nd and 3rd sample on) or
        # absent.  Values never mix two ticks: they must equal the JointState's.
        return self._matched_by_value(joints)

    def _matched_by_value(self, joints: list[Received]) -> Optional[Sample]:
        """Match by equal values; accelerations by the closest receive time."""
        for entry in reversed(joints):
            joint = entry.value
            values = self._crank(joint)
            times = []
            for topic in SHARED_WITH_JOINT_STATE:
                found = next((item for item in reversed(self.floats[topic].history)
                              if self._agrees(joint, topic, item.value)), None)
                if found is None:
                    break
                values[topic] = found.value
                times.append(found.time)
            else:
                reference = sum(times) / len(times)
                for topic in ('coupler_acceleration', 'slider_angular_acceleration'):
                    history = self.floats[topic].history
                    if not history:
                        break
                    values[topic] = min(history, key=lambda item: abs(item.time - reference)
                                        ).value
                else:
                    return Sample(joint.stamp_ns, values, 'value')
        return None

    def latest_sample(self) -> Sample:
        """Return the newest value of each topic, unmatched (NaN where none yet)."""
        values = {field: math.nan for field in FIELDS}
        stamp_ns = 0
        if self.joint_states.history:
            joint = self.joint_states.history[-1].value
            values.update(self._crank(joint))
            stamp_ns = joint.stamp_ns
        for topic, track in self.floats.items():
            if track.history:
                values[topic] = track.history[-1].value
        return Sample(stamp_ns, values, 'latest')


def _sequence(sequence: Optional[int]) -> Optional[int]:
    return None if sequence in _UNSUPPORTED_SEQUENCE else sequence


def format_stamp(stamp_ns: int) -> str:
    """Seconds with nanoseconds, e.g. ``1712345678.000000123 s``."""
    seconds, nanoseconds = divmod(stamp_ns, 1_000_000_000)
    return f'{seconds}.{nanoseconds:09d} s'


def format_value(field: str, value: float) -> str:
    """``value unit [human value human unit]``, e.g. ``0.02347 m [23.470 mm]``."""
    unit, human_unit, factor = UNITS[field]
    if math.isnan(value):
        return f'{"-":>17} {unit:<7}'
    return f'{value:>17.10g} {unit:<7} [{value * factor:12.4f} {human_unit}]'


def render_sample(sample: Sample) -> list[str]:
    """Lines ``field: value unit [human]`` of one sample, and its stamp."""
    how = {'sequence': f'one tick (publication #{sample.sequence}, values checked '
                       'against joint_states)',
           'value': 'one tick (matched by value)',
           'latest': 'latest value of each topic (not matched to one tick)'}[sample.matched]
    lines = [f'{"stamp":<28}: {format_stamp(sample.stamp_ns) if sample.stamp_ns else "-"}',
             f'{"sample":<28}: {how}']
    lines += [f'{field:<28}: {format_value(field, sample.values[field])}' for field in FIELDS]
    return lines


def render_view(state: MonitorState, names: dict[str, str], now: float) -> list[str]:
    """Return the lines of one refresh of the live view."""
    sample = state.matched_sample() or state.latest_sample()
    lines = render_sample(sample)
    lines.append('')
    lines.append(f'{"topic":<44} {"rate [Hz]":>10} {"messages":>9} {"last [s ago]":>13}')
    for track in state.tracks:
        age = track.last_age(now)
        lines.append(f'{names[track.name]:<44} {track.rate(now):>10.1f} {track.count:>9d} '
                     f'{"-" if math.isinf(age) else f"{age:.3f}":>13}')
    return lines


class _Screen:
    """Writes refreshes: redrawn in place on a TTY, plain blocks otherwise."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.tty = stream.isatty()
        self._first = True

    def show(self, lines: list[str], header: str) -> None:
        if self.tty:
            text = '\x1b[H' + ''.join(f'{line}\x1b[K\n' for line in [header, ''] + lines) + \
                '\x1b[J'
            if self._first:
                text = '\x1b[2J' + text
        else:
            text = ('' if self._first else '\n') + '\n'.join([header] + lines) + '\n'
        self._first = False
        self.stream.write(text)
        self.stream.flush()


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='iscm-monitor',
        description='Live view of the topics of iscm_node: joint_states and the six Float64 '
                    'state topics, with units, receive rates and stamps.')
    parser.add_argument('--namespace', default='', metavar='NS',
                        help="namespace of the node's topics (default: '', the root)")
    parser.add_argument('--once', action='store_true',
                        help='print one sample (seven values of one tick) and exit')
    parser.add_argument('--timeout', type=float, default=None, metavar='S',
                        help='exit 1 if nothing arrives within S seconds (with --once: if no '
                             'complete sample does; default 10 s with --once, else none)')
    parser.add_argument('--rate', type=float, default=5.0, metavar='HZ',
                        help='refresh rate of the live view (default: 5 Hz)')
    return parser


def _check_arguments(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0.0):
        parser.error(f'--timeout {args.timeout!r}: must be > 0 seconds')
    if not (math.isfinite(args.rate) and 0.0 < args.rate <= 100.0):
        parser.error(f'--rate {args.rate!r}: must be within (0, 100] Hz')
    if args.once and args.timeout is None:
        args.timeout = 10.0


def _nothing_message(state: MonitorState, names: dict[str, str], timeout: float,
                     once: bool) -> str:
    silent = [names[track.name] for track in state.tracks if not track.count]
    domain = os.environ.get('ROS_DOMAIN_ID', '0')
    if once and state.anything:
        what = (f'no complete sample within {timeout:g} s (no message on '
                f'{", ".join(silent)})' if silent else
                f'no seven values of one tick matched within {timeout:g} s')
    else:
        what = (f'no message on {names[JOINT_STATES_TOPIC]} or the state topics '
                f'within {timeout:g} s')
    return (f'iscm-monitor: {what}; is iscm_node running with these topics '
            f'(ROS_DOMAIN_ID={domain})?')


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``iscm-monitor``; see the module docstring for the exit status."""
    arguments = list(sys.argv[1:] if argv is None else argv)
    parser = _parser()
    args = parser.parse_args(rclpy.utilities.remove_ros_args(['iscm-monitor'] + arguments)[1:])
    _check_arguments(parser, args)
    names = topic_names(args.namespace)

    with STOP.handling():
        return _monitor(arguments, args, names, STOP)


def _monitor(arguments: list[str], args: argparse.Namespace, names: dict[str, str],
             stop: StopRequest) -> int:
    try:
        with ros_session(rclpy, ['iscm-monitor'] + arguments, Context()) as session:
            stop.checkpoint()  # stopped before the node exists: nothing to finish
            node = session.add_node(rclpy.create_node(
                f'iscm_monitor_{os.getpid()}', context=session.context,
                start_parameter_services=False))
            executor = session.add_executor(SingleThreadedExecutor(context=session.context))
            executor.add_node(node)
            state = MonitorState()
            _subscribe(node, names, state)
            return _run(args, state, names, executor, stop)
    except Exception as error:  # one line, not a traceback
        if stop.requested:
            return 0
        print(f'iscm-monitor: error: {" ".join(str(error).split())}', file=sys.stderr)
        return 2


def _subscribe(node: Node, names: dict[str, str], state: MonitorState) -> None:
    # Best effort is compatible with reliable and best-effort publishers alike.
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                     reliability=ReliabilityPolicy.BEST_EFFORT)

    def on_joint_state(message: JointState, info: dict) -> None:
        stamp = message.header.stamp
        state.add_joint_state(
            JointValues(stamp.sec * 1_000_000_000 + stamp.nanosec, message.name,
                        message.position, message.velocity),
            info.get('publication_sequence_number'), time.monotonic())

    node.create_subscription(JointState, names[JOINT_STATES_TOPIC], on_joint_state, qos)
    for topic in FLOAT_TOPICS:
        def on_float(message: Float64, info: dict, topic: str = topic) -> None:
            state.add_float(topic, message.data, info.get('publication_sequence_number'),
                            time.monotonic())

        node.create_subscription(Float64, names[topic], on_float, qos)


def _run(args: argparse.Namespace, state: MonitorState, names: dict[str, str],
         executor: Executor, stop: StopRequest) -> int:
    start = time.monotonic()
    period = 1.0 / args.rate
    next_refresh = start + min(period, 0.5)
    screen = _Screen(sys.stdout)
    header = (f'iscm-monitor  namespace {names[JOINT_STATES_TOPIC].rsplit("/", 1)[0] or "/"}  '
              f'ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")}  (Ctrl-C to quit)')
    try:
        while not stop.requested:
            executor.spin_once(timeout_sec=0.02)
            now = time.monotonic()
            if args.once:
                sample = state.matched_sample()
                if sample is not None:
                    sys.stdout.write('\n'.join(render_sample(sample)) + '\n')
                    sys.stdout.flush()
                    return 0
            if args.timeout is not None and now - start > args.timeout and (
                    args.once or not state.anything):
                print(_nothing_message(state, names, args.timeout, args.once), file=sys.stderr)
                return 1
            if not args.once and now >= next_refresh:
                next_refresh = max(next_refresh + period, now)
                screen.show(render_view(state, names, now), header)
    except BrokenPipeError:
        # Output piped into e.g. `head`, which has gone: nothing more to say.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    return 0


if __name__ == '__main__':
    sys.exit(main())

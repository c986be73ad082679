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
Every subscription the package creates stays bounded under a flood (issue 18).

Several flood publishers, each in its own process, aim at 45 kHz together (>= 20 kHz
asserted) for a few seconds while the node's RSS is sampled.  Asserted:

- memory: the node's RSS settles -- at most RSS_RISE_KIB above its level before the flood
  (DDS buffers for three more writers), and at most RSS_GROWTH_KIB more over the flood's
  second half: a queue that kept a share of the samples (~0.8 KiB each) grows by several
  MiB a second, linearly, for as long as the flood lasts;
- latency: the stamped samples the node publishes during the flood are fresh (the median
  age at the listener within ANSWER_S -- a backlog would age them by seconds; a drive
  output carries its input's stamp, a road-mode output its tick's), its parameter service
  answers within ANSWER_S (median), and right after the flood a fresh sample from the
  test is answered within ANSWER_S (median of FRESH).

What "answered" means is per input (a :class:`Fresh`): a JointState by its stamp on
``joint_states``; a Float64, which has no stamp, by its value -- ``road_height_command``
when ``road_height`` carries it, ``strut_force_command`` when ``strut_force`` (spring +
damper + the applied command, no integration between them) jumps by it on a corner at
rest on a flat road, iscm-skyhook's ``body_velocity`` when ``strut_force_command`` is
-gain times it, its ``strut_velocity`` when a semi-active command the old one held back
passes.

The nodes run with their default ``executor: auto``, which runs a node with inputs
single_threaded (docs/drives.md "Flood policy"): the ``events`` executor (rclpy's
EventsExecutor) queues one event per arriving message, the samples the depth-1 history
already dropped included, and that queue has no bound (measured: +20 MiB in 6 s at
38 kHz).  Each node's log says what ``auto`` chose.
One entry of SUBSCRIPTIONS per subscription: a new command topic is one more line.
"""

import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import threading
import time
from typing import Any, Callable, NamedTuple, Optional

from iscm_ros.interface import (DRIVE_TOPIC, ROAD_HEIGHT_COMMAND_TOPIC,
                                STRUT_FORCE_COMMAND_TOPIC)
from macpherson_harness import corner_node
import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import (get_parameters, Listener, NodeProcess, REPO, ros_environment,
                         stamp_ns)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FLOOD = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                     'support', 'flood.py')
#: Flood publishers (processes), and how long they flood [s].
FLOODS, SECONDS = 3, 5.0
#: How long after they are started the floods begin together [s] (they discover the node).
START_S = 3.0
#: The rate each flood aims at, and the rate the floods must reach together [Hz].
RATE, MIN_RATE = 15_000.0, 20_000.0
#: The RSS rise [KiB] over the level before the flood that a bounded node stays under.
RSS_RISE_KIB = 8192
#: The RSS growth [KiB] over the flood's second half that a bounded node stays under.
RSS_GROWTH_KIB = 2048
#: Fresh samples sent after the flood, parameter requests during it, and the median age or
#: delay of an answer [s].
FRESH, REQUESTS, ANSWER_S = 3, 5, 0.5
#: How long a fresh sample may go unanswered before the test fails [s].
FRESH_TIMEOUT_S = 10.0
#: A fresh sample unanswered this long is sent again [s]: the inputs are best effort, so
#: DDS may drop one on a loaded host; the delay still counts from the first send.
RESEND_S = 0.25
#: The line a node with inputs logs for its default executor.
AUTO_LINE = 'executor auto: single_threaded'
QUARTER_CAR = os.path.join(REPO, 'config', 'quarter_car.yaml')
#: The road plant: four steps a sample, no markers (test_macpherson_road.py's rates).
ROAD = {'drive.mode': 'road', 'publish_rate': 250.0, 'marker_rate': 0.0}
#: The strut force [N] a fresh strut_force_command asks for (ride.max_force is 5000 N).
FRESH_FORCE = 2000.0
#: iscm-skyhook's gain [N s/m] and the body velocity [m/s] of its probes.
GAIN, PROBE_VELOCITY = 2000.0, 0.1


def received_since(listener: Listener, topic: str, since: float) -> list[Any]:
    """Return the messages on ``topic`` received at or after ``since`` (time.time())."""
    with listener.lock:
        return [message for at, message in listener.messages.get(topic, []) if at >= since]


class Fresh:
    """
    How a fresh sample reaches a node after the flood, and how its answer is recognised.

    :meth:`subscribe` subscribes the listener to what the answer comes on (before the node
    starts), :meth:`ready` waits until the node publishes it, :meth:`probe` sends the
    ``k``-th fresh sample on ``publisher`` and returns how long its answer took [s].
    """

    #: The output topic whose stamps tell the age of what the node publishes (None: none).
    stamped: Optional[str] = 'joint_states'

    def subscribe(self, listener: Listener, namespace: str) -> None:
        listener.subscribe(f'{namespace}/joint_states', JointState)

    def ready(self, listener: Listener, namespace: str) -> None:
        assert listener.wait_for(lambda: listener.received(f'{namespace}/joint_states'), 30.0)

    def probe(self, listener: Listener, namespace: str, publisher: Any, kind: str,
              k: int) -> float:
        raise NotImplementedError

    @staticmethod
    def wait_answer(listener: Listener, send: Callable[[], None], answered: Callable[[], bool],
                    what: str) -> float:
        """Send, re-send every RESEND_S until ``answered()``; return the delay since the first."""
        sent = time.monotonic()
        deadline = sent + FRESH_TIMEOUT_S
        while True:
            send()
            if listener.wait_for(answered, min(RESEND_S, deadline - time.monotonic())):
                return time.monotonic() - sent
            assert time.monotonic() < deadline, f'no answer to the fresh {what} after the flood'


class StampedJointState(Fresh):
    """A drive_joint_states sample: answered when joint_states carries its stamp."""

    def ready(self, listener: Listener, namespace: str) -> None:
        """Wait for nothing: a follower publishes only what it is sent."""

    def probe(self, listener, namespace, publisher, kind, k):
        stamp, topic = time.time_ns(), f'{namespace}/joint_states'
        sample = fresh_sample(kind, stamp)
        return self.wait_answer(listener, lambda: publisher.publish(sample), lambda: any(
            stamp_ns(m) == stamp for m in listener.received(topic)), f'sample stamped {stamp}')


class HeldValue(Fresh):
    """A road_height_command: answered when road_height carries its (distinct) value."""

    #: The fresh heights [m]: none a flood of amplitude below 1 cm about 0 sends.
    VALUES = (0.02, 0.025, 0.015)

    def subscribe(self, listener, namespace):
        super().subscribe(listener, namespace)
        listener.subscribe(f'{namespace}/road_height', Float64)

    def probe(self, listener, namespace, publisher, kind, k):
        value, topic = self.VALUES[k % len(self.VALUES)], f'{namespace}/road_height'
        since = time.time()
        return self.wait_answer(listener, lambda: publisher.publish(Float64(data=value)),
                                lambda: any(m.data == value
                                            for m in received_since(listener, topic, since)),
                                f'road height {value} m')


class ForceJump(Fresh):
    """
    A strut_force_command on a corner at rest: answered when strut_force jumps by it.

    strut_force is spring + damper + the applied command: the command appears in it at
    the next plant step, the spring and damper move only as the body does.  The rest
    value is the one before the flood (at rest the strut carries the body whatever the
    command, so only a change of command makes a jump).  Each probe first sends 0 N (ending
    the last pulse) until strut_force has stayed at rest for REST_S, in samples received
    well after the last pulse's command was dropped anyway (ride.command_timeout, 0.1 s),
    so a lost 0 N cannot leave a pulse held under the next probe.
    """

    #: How long strut_force must stay at rest, and how long after the last pulse the
    #: samples that prove it start (ride.command_timeout is 0.1 s) [s].
    REST_S, PULSE_HOLD_S = 0.1, 0.3

    def subscribe(self, listener, namespace):
        super().subscribe(listener, namespace)
        listener.subscribe(f'{namespace}/strut_force', Float64)
        self.rest: Optional[float] = None
        self.pulse_end = 0.0  # time.time() when the last pulse was answered

    def ready(self, listener, namespace):
        topic = f'{namespace}/strut_force'
        assert listener.wait_for(lambda: listener.received(topic), 30.0)
        self.rest = listener.received(topic)[-1].data

    def probe(self, listener, namespace, publisher, kind, k):
        topic, rest = f'{namespace}/strut_force', self.rest

        def at_rest() -> bool:
            now = time.time()
            if now - self.pulse_end < self.PULSE_HOLD_S + self.REST_S:
                return False
            recent = received_since(listener, topic, now - self.REST_S)
            return len(recent) >= 5 and all(abs(m.data - rest) < 0.05 * FRESH_FORCE
                                            for m in recent)

        def jumped() -> bool:
            return any(m.data - rest > 0.5 * FRESH_FORCE
                       for m in received_since(listener, topic, since))

        self.wait_answer(listener, lambda: publisher.publish(Float64(data=0.0)), at_rest,
                         f'0 N (a rest to probe at; strut_force at rest {rest} N)')
        since = time.time()
        delay = self.wait_answer(
            listener, lambda: publisher.publish(Float64(data=FRESH_FORCE)), jumped,
            f'strut force command {FRESH_FORCE} N (probe {k}; strut_force at rest {rest} N)')
        self.pulse_end = time.time()
        return delay


class SkyhookCommand(Fresh):
    """A body_velocity of iscm-skyhook: answered when strut_force_command is -gain times it."""

    stamped = None  # Float64 in and out
    #: The fresh body velocities [m/s]: none a flood of amplitude below 0.05 about 0 sends.
    VALUES = (0.1, -0.125, 0.15)

    def subscribe(self, listener, namespace):
        listener.subscribe(f'{namespace}/{STRUT_FORCE_COMMAND_TOPIC}', Float64)

    def ready(self, listener, namespace):
        """Wait for nothing: it publishes only on a body_velocity."""

    def probe(self, listener, namespace, publisher, kind, k):
        value = self.VALUES[k % len(self.VALUES)]
        topic = f'{namespace}/{STRUT_FORCE_COMMAND_TOPIC}'
        since = time.time()
        return self.wait_answer(listener, lambda: publisher.publish(Float64(data=value)),
                                lambda: any(m.data == -GAIN * value
                                            for m in received_since(listener, topic, since)),
                                f'body velocity {value} m/s')


class SemiActiveGate(SkyhookCommand):
    """
    A strut_velocity of a semi-active iscm-skyhook: answered when it lets a command pass.

    The flood's strut velocities are all negative (shortening), so the command for a
    positive body velocity (-gain v < 0) is one no damper gives there: 0.  Every
    PING_S the test sends that body velocity; after a fresh positive strut velocity the
    command -gain v passes.  Each probe first closes the gate with a negative one.
    """

    PING_S = 0.01

    def probe(self, listener, namespace, publisher, kind, k):
        topic = f'{namespace}/{STRUT_FORCE_COMMAND_TOPIC}'
        body = listener.node.create_publisher(
            Float64, f'{namespace}/body_velocity',
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        try:
            assert listener.wait_for(lambda: body.get_subscription_count() > 0, 30.0)
            # A negative strut velocity (the flood's sign) closes the gate; a positive opens it.
            self._until(listener, body, topic, 0.0, 'a closed gate', publisher, -1.0)
            since, sent = time.time(), time.monotonic()
            return self._until(listener, body, topic, -GAIN * PROBE_VELOCITY,
                               'strut velocity 1.0 m/s', publisher, 1.0, since) - sent
        finally:
            listener.node.destroy_publisher(body)

    def _until(self, listener, body, topic, command, what, strut, velocity, since=None):
        """
        Ping body_velocity until ``command`` is answered; return time.monotonic() then.

        The strut ``velocity`` is sent on ``strut`` first and again every RESEND_S.
        """
        since = time.time() if since is None else since
        deadline = time.monotonic() + FRESH_TIMEOUT_S
        resend_at = time.monotonic()
        while time.monotonic() < deadline:
            if time.monotonic() >= resend_at:
                strut.publish(Float64(data=velocity))
                resend_at = time.monotonic() + RESEND_S
            body.publish(Float64(data=PROBE_VELOCITY))
            time.sleep(self.PING_S)
            if any(m.data == command for m in received_since(listener, topic, since)):
                return time.monotonic()
        raise AssertionError(f'no answer to the fresh {what} after the flood')


class Subscription(NamedTuple):
    """A subscription of a node: how to start the node and what to flood it with."""

    start: Callable[[int, str], NodeProcess]  # (domain, namespace) -> the node
    topic: str  # relative to the node's namespace
    kind: str  # flood.py's KIND
    fresh: Fresh  # how a fresh sample is sent after the flood and its answer recognised
    node_name: str  # the node's name, for its parameter service


def iscm_node(domain: int, namespace: str) -> NodeProcess:
    return NodeProcess(domain, namespace=namespace, parameters={'drive.mode': 'joint_state'})


def macpherson_node(domain: int, namespace: str) -> NodeProcess:
    return corner_node(domain, namespace=namespace, parameters={
        'drive.mode': 'joint_state', 'drive.joint': 'lower_arm_joint'})


def road_node(domain: int, namespace: str, **parameters: Any) -> NodeProcess:
    """macpherson_node's road plant of config/quarter_car.yaml (a flat road, at rest)."""
    return corner_node(domain, namespace=namespace, params_file=QUARTER_CAR,
                       parameters={**ROAD, **parameters})


def topic_road_node(domain: int, namespace: str) -> NodeProcess:
    return road_node(domain, namespace, **{'road.profile': 'topic'})


def skyhook(domain: int, namespace: str, **parameters: Any) -> NodeProcess:
    found = shutil.which('iscm-skyhook') or shutil.which(
        'iscm-skyhook', path=os.path.dirname(sys.executable))
    assert found, 'iscm-skyhook is not installed'
    return NodeProcess(domain, params_file=None, namespace=namespace, executable=[found],
                       parameters={'gain': GAIN, **parameters})


def semi_active_skyhook(domain: int, namespace: str) -> NodeProcess:
    return skyhook(domain, namespace, semi_active=True)


SUBSCRIPTIONS = {
    'iscm_node/drive_joint_states': Subscription(
        iscm_node, DRIVE_TOPIC, 'joint_state:crank_joint:0.5:0.3', StampedJointState(),
        'iscm_node'),
    'macpherson_node/drive_joint_states': Subscription(
        macpherson_node, DRIVE_TOPIC, 'joint_state:lower_arm_joint:0.0:0.05',
        StampedJointState(), 'macpherson_node'),
    'macpherson_node/strut_force_command': Subscription(
        road_node, STRUT_FORCE_COMMAND_TOPIC, 'float64:0.0:5.0', ForceJump(),
        'macpherson_node'),
    'macpherson_node/road_height_command': Subscription(
        topic_road_node, ROAD_HEIGHT_COMMAND_TOPIC, 'float64:0.0:0.002', HeldValue(),
        'macpherson_node'),
    'iscm_skyhook/body_velocity': Subscription(
        skyhook, 'body_velocity', 'float64:0.0:0.02', SkyhookCommand(), 'iscm_skyhook'),
    'iscm_skyhook/strut_velocity': Subscription(
        semi_active_skyhook, 'strut_velocity', 'float64:-0.5:0.1', SemiActiveGate(),
        'iscm_skyhook'),
}


def rss_kib(pid: int) -> int:
    """Return the resident set size of process ``pid`` [KiB]."""
    with open(f'/proc/{pid}/status', encoding='ascii') as status:
        for line in status:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    raise RuntimeError(f'no VmRSS for process {pid}')


class RssSampler:
    """Sample the RSS of process ``pid`` every ``period`` s in a thread: (time.time(), KiB)."""

    def __init__(self, pid: int, period: float = 0.1) -> None:
        self.samples: list[tuple[float, int]] = []
        self._pid, self._period = pid, period
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stopped.wait(self._period):
            self.samples.append((time.time(), rss_kib(self._pid)))

    def stop(self) -> None:
        """Stop sampling."""
        self._stopped.set()
        self._thread.join()


def answer_delay(listener: Listener, client, timeout: float = 10.0) -> float:
    """Send one GetParameters request on ``client``; return how long the answer took [s]."""
    sent = time.monotonic()
    future = client.call_async(GetParameters.Request(names=['drive.mode']))
    assert listener.wait_for(future.done, timeout), 'the parameter service did not answer'
    return time.monotonic() - sent


def fresh_sample(kind: str, stamp: int):
    """Build the message a flood of ``kind`` would send at ``stamp``, built in this process."""
    sys.path.insert(0, os.path.dirname(FLOOD))
    from flood import BUILDERS
    builder, *arguments = kind.split(':')
    return BUILDERS[builder](*arguments)[1](stamp)


@pytest.mark.parametrize('name', list(SUBSCRIPTIONS))
def test_a_flood_keeps_memory_bounded_and_fresh_samples_answered(domain, name):
    case = SUBSCRIPTIONS[name]
    namespace, fresh = '/flood', case.fresh
    topic = f'{namespace}/{case.topic}'
    stamped = None if fresh.stamped is None else f'{namespace}/{fresh.stamped}'
    message_type = JointState if case.kind.startswith('joint_state') else Float64
    with Listener(domain) as listener, case.start(domain, namespace) as node:
        fresh.subscribe(listener, namespace)
        publisher = listener.node.create_publisher(
            message_type, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        assert listener.wait_for(lambda: publisher.get_subscription_count() > 0, 30.0)
        client = listener.node.create_client(GetParameters,
                                             f'{namespace}/{case.node_name}/get_parameters')
        assert client.wait_for_service(timeout_sec=30.0)
        answer_delay(listener, client)  # the first request matches the reply path
        fresh.ready(listener, namespace)
        before = rss_kib(node.process.pid)
        start_at = time.time() + START_S
        floods = [subprocess.Popen([sys.executable, FLOOD, topic, case.kind, str(SECONDS),
                                    str(start_at), str(RATE)],
                                   env=ros_environment(domain), stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
                  for _ in range(FLOODS)]
        sampler = RssSampler(node.process.pid)
        try:
            services = []
            while any(flood.poll() is None for flood in floods):
                time.sleep(0.5)
                if len(services) < REQUESTS:
                    services.append(answer_delay(listener, client))
            reports = [json.loads(flood.communicate(timeout=60.0)[0].splitlines()[-1])
                       for flood in floods]
        finally:
            sampler.stop()
            for flood in floods:
                if flood.poll() is None:
                    flood.kill()
                    flood.communicate()
        # The flood proper: from the last flood's start to the first one's end.
        start = max(report['start'] for report in reports)
        end = min(report['start'] + report['seconds'] for report in reports)
        with listener.lock:
            ages = [] if stamped is None else [
                received - stamp_ns(message) * 1e-9
                for received, message in listener.messages[stamped] if start <= received <= end]
        delays = [fresh.probe(listener, namespace, publisher, case.kind, k)
                  for k in range(FRESH)]
        after = rss_kib(node.process.pid)
        status, _ = node.stop()
    rate = sum(report['sent'] / report['seconds'] for report in reports)
    flooded = [kib for at, kib in sampler.samples if start <= at <= end]
    second_half = [kib for at, kib in sampler.samples if (start + end) / 2 <= at <= end]
    print(f'{name}: {FLOODS} floods at {rate:.0f} Hz together, {len(ages)} stamped outputs '
          f'during the flood, median age '
          f'{statistics.median(ages) if ages else math.nan:.3f} s; fresh samples '
          f'answered in {[round(delay, 3) for delay in delays]} s; parameter service '
          f'during the flood {[round(delay, 3) for delay in services]} s; node RSS '
          f'{before} KiB before, {flooded[::5]} KiB over the flood (every 0.5 s), {after} '
          f'KiB after; load average {os.getloadavg()[0]:.1f}')
    assert status == 0, node.stderr[-2000:]
    assert 'Traceback' not in node.stderr
    # The default executor, auto, chose the flood-safe one: one INFO line says so.
    chosen = [line for line in (node.stderr + node.stdout).splitlines() if AUTO_LINE in line]
    assert len(chosen) == 1 and 'INFO' in chosen[0], node.stderr[-2000:]
    assert rate >= MIN_RATE, f'the floods reached only {rate:.0f} Hz'
    assert end - start >= 0.5 * SECONDS, f'the floods overlapped for {end - start:.1f} s only'
    assert max(flooded) - before <= RSS_RISE_KIB, (before, flooded)
    assert max(second_half) - second_half[0] <= RSS_GROWTH_KIB, second_half
    assert len(services) >= 3 and statistics.median(services) <= ANSWER_S, services
    if stamped is not None:
        # The node published during the flood, fresh samples (newest wins), not a backlog.
        assert len(ages) > FRESH and statistics.median(ages) <= ANSWER_S, ages[-20:]
    assert statistics.median(delays) <= ANSWER_S, delays


def test_a_publish_only_node_keeps_the_events_executor(domain):
    """``executor: auto`` on a node without inputs (iscm_node's clock drive): events."""
    namespace = '/auto'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace) as node:
        listener.subscribe(f'{namespace}/joint_states', JointState)
        assert listener.wait_for_messages(f'{namespace}/joint_states', 10)
        status, _ = node.stop()
    assert status == 0, node.stderr[-2000:]
    chosen = [line for line in (node.stderr + node.stdout).splitlines()
              if 'executor auto:' in line]
    assert len(chosen) == 1 and 'INFO' in chosen[0], node.stderr[-2000:]
    assert 'executor auto: events (publish-only)' in chosen[0]


def test_a_node_on_sim_time_runs_single_threaded(domain):
    """``executor: auto`` with use_sim_time: /clock is an input, single_threaded."""
    with Listener(domain) as listener, NodeProcess(
            domain, namespace='/sim', parameters={'use_sim_time': True}) as node:
        # An answered request: the node spins, on the executor it has logged.
        assert get_parameters(listener, '/sim/iscm_node', ['executor'], timeout=30.0) == {
            'executor': 'auto'}
        status, _ = node.stop()
    assert status == 0, node.stderr[-2000:]
    chosen = [line for line in (node.stderr + node.stdout).splitlines()
              if 'executor auto:' in line]
    assert len(chosen) == 1 and AUTO_LINE in chosen[0], node.stderr[-2000:]


def test_an_explicit_executor_is_kept_on_a_node_with_inputs(domain):
    """``executor: events`` set on a follower runs it as before: no auto, samples answered."""
    namespace, fresh = '/explicit', StampedJointState()
    kind = SUBSCRIPTIONS['iscm_node/drive_joint_states'].kind
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace, parameters={
            'drive.mode': 'joint_state', 'executor': 'events'}) as node:
        fresh.subscribe(listener, namespace)
        publisher = listener.node.create_publisher(
            JointState, f'{namespace}/{DRIVE_TOPIC}',
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        assert listener.wait_for(lambda: publisher.get_subscription_count() > 0, 30.0)
        # Until the node has matched this writer too (discovery goes both ways), a sample
        # to its best-effort reader is dropped: repeat the first one until it is answered.
        answers = f'{namespace}/joint_states'
        assert listener.wait_for(lambda: listener.received(answers) or publisher.publish(
            fresh_sample(kind, time.time_ns())), 30.0)
        delays = [fresh.probe(listener, namespace, publisher, kind, k) for k in range(FRESH)]
        status, _ = node.stop()
    assert status == 0, node.stderr[-2000:]
    assert 'executor auto' not in node.stderr + node.stdout
    assert statistics.median(delays) <= ANSWER_S, delays

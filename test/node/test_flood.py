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
- latency: the samples the node answers during the flood are fresh (each output carries
  its input's stamp, the wall clock at publishing: the median age at the listener within
  ANSWER_S -- a backlog would age them by seconds), its parameter service answers within
  ANSWER_S (median), and right after the flood a fresh sample from the test is answered
  within ANSWER_S (median of FRESH).

The nodes run with ``executor: single_threaded``, the flood-safe executor of
docs/drives.md "Flood policy": the default ``events`` executor (rclpy's EventsExecutor)
queues one event per arriving message, the samples the depth-1 history already dropped
included, and that queue has no bound (measured here: +20 MiB in 6 s at 38 kHz).
One entry of SUBSCRIPTIONS per subscription: a new command topic is one more line.
"""

import json
import math
import os
import statistics
import subprocess
import sys
import threading
import time
from typing import Callable, NamedTuple

from iscm_ros.interface import DRIVE_TOPIC
from macpherson_harness import corner_node
import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import Listener, NodeProcess, ros_environment, stamp_ns
from sensor_msgs.msg import JointState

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
#: The executor a flooded node runs (see the module docstring).
EXECUTOR = {'executor': 'single_threaded'}


class Subscription(NamedTuple):
    """A subscription of a node: how to start the node and what to flood it with."""

    start: Callable[[int, str], NodeProcess]  # (domain, namespace) -> the node
    topic: str  # relative to the node's namespace
    kind: str  # flood.py's KIND
    answer: str  # the output topic whose message carries a fresh sample's stamp
    node_name: str  # the node's name, for its parameter service


def iscm_node(domain: int, namespace: str) -> NodeProcess:
    return NodeProcess(domain, namespace=namespace,
                       parameters={'drive.mode': 'joint_state', **EXECUTOR})


def macpherson_node(domain: int, namespace: str) -> NodeProcess:
    return corner_node(domain, namespace=namespace, parameters={
        'drive.mode': 'joint_state', 'drive.joint': 'lower_arm_joint', **EXECUTOR})


SUBSCRIPTIONS = {
    'iscm_node/drive_joint_states': Subscription(
        iscm_node, DRIVE_TOPIC, 'joint_state:crank_joint:0.5:0.3', 'joint_states', 'iscm_node'),
    'macpherson_node/drive_joint_states': Subscription(
        macpherson_node, DRIVE_TOPIC, 'joint_state:lower_arm_joint:0.0:0.05', 'joint_states',
        'macpherson_node'),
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
    namespace = '/flood'
    topic, answer = f'{namespace}/{case.topic}', f'{namespace}/{case.answer}'
    with Listener(domain) as listener, case.start(domain, namespace) as node:
        listener.subscribe(answer, JointState)
        publisher = listener.node.create_publisher(
            JointState, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        assert listener.wait_for(lambda: publisher.get_subscription_count() > 0, 30.0)
        client = listener.node.create_client(GetParameters,
                                             f'{namespace}/{case.node_name}/get_parameters')
        assert client.wait_for_service(timeout_sec=30.0)
        answer_delay(listener, client)  # the first request matches the reply path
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
        with listener.lock:
            ages = [received - stamp_ns(message) * 1e-9
                    for received, message in listener.messages[answer]]
        delays = []
        for _ in range(FRESH):
            stamp, sent = time.time_ns(), time.monotonic()
            publisher.publish(fresh_sample(case.kind, stamp))
            assert listener.wait_for(lambda: any(
                stamp_ns(m) == stamp for m in listener.received(answer)), 10.0), \
                f'no answer to the fresh sample stamped {stamp} after the flood'
            delays.append(time.monotonic() - sent)
        after = rss_kib(node.process.pid)
        status, _ = node.stop()
    rate = sum(report['sent'] / report['seconds'] for report in reports)
    # The flood proper: from the last flood's start to the first one's end.
    start = max(report['start'] for report in reports)
    end = min(report['start'] + report['seconds'] for report in reports)
    flooded = [kib for at, kib in sampler.samples if start <= at <= end]
    second_half = [kib for at, kib in sampler.samples if (start + end) / 2 <= at <= end]
    print(f'{name}: {FLOODS} floods at {rate:.0f} Hz together, {len(ages)} answers, median '
          f'age {statistics.median(ages) if ages else math.nan:.3f} s; fresh samples '
          f'answered in {[round(delay, 3) for delay in delays]} s; parameter service '
          f'during the flood {[round(delay, 3) for delay in services]} s; node RSS '
          f'{before} KiB before, {flooded[::5]} KiB over the flood (every 0.5 s), {after} '
          f'KiB after')
    assert status == 0, node.stderr[-2000:]
    assert 'Traceback' not in node.stderr
    assert rate >= MIN_RATE, f'the floods reached only {rate:.0f} Hz'
    assert end - start >= 0.5 * SECONDS, f'the floods overlapped for {end - start:.1f} s only'
    assert max(flooded) - before <= RSS_RISE_KIB, (before, flooded)
    assert max(second_half) - second_half[0] <= RSS_GROWTH_KIB, second_half
    assert len(services) >= 3 and statistics.median(services) <= ANSWER_S, services
    # The node answered the flood, with fresh samples (newest wins), not a backlog.
    assert len(ages) > FRESH and statistics.median(ages) <= ANSWER_S, ages[-20:]
    assert statistics.median(delays) <= ANSWER_S, delays

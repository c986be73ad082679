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

"""One node run: start the node process, record it for a window, stop it, summarise."""

from __future__ import annotations

import math
import signal
import subprocess
import tempfile
import time
from typing import Any, Callable, Optional, Sequence

from iscm_ros.interface import FLOAT_TOPICS, STATE_TOPICS
from iscm_ros.node.shutdown import STOP
from iscm_ros.tools.bench.cpu import machine_busy_seconds, process_cpu_seconds
from iscm_ros.tools.bench.files import ros_environment
from iscm_ros.tools.bench.recorder import Recorder, StateStream
from iscm_ros.tools.ros_env import random_domain_id
import numpy as np


def _percentiles(values: np.ndarray) -> tuple[float, float, float]:
    if values.size == 0:
        return (math.nan, math.nan, math.nan)
    p50, p99 = np.percentile(values, [50.0, 99.0])
    return float(p50), float(p99), float(values.max())


def summarise(rate: float, window_s: float, joint_states: list[tuple[int, int]],
              counts: list[int], cpu_s: float,
              topics: Sequence[str] = STATE_TOPICS) -> dict[str, Any]:
    """Compute the figures of one node run from the (receipt, stamp) pairs on ``topics``."""
    received = np.array([receipt for receipt, _ in joint_states], dtype=np.int64)
    stamps = np.array([stamp for _, stamp in joint_states], dtype=np.int64)
    order = np.argsort(stamps, kind='stable')
    periods = np.diff(stamps[order]).astype(np.float64)
    deviation_ms = np.abs(periods - 1e9 / rate) * 1e-6
    latency_ms = (received - stamps).astype(np.float64) * 1e-6
    dev50, dev99, dev_max = _percentiles(deviation_ms)
    lat50, lat99, lat_max = _percentiles(latency_ms)
    topic_rates = {topic: count / window_s for topic, count in zip(topics, counts)}
    achieved = min(topic_rates.values())
    return {
        'window_s': window_s,
        'samples': int(counts[0]),
        'topic_rates_hz': topic_rates,
        'achieved_rate_hz': achieved,
        'achieved_rate_fraction': achieved / rate,
        'period_dev_p50_ms': dev50,
        'period_dev_p99_ms': dev99,
        'period_dev_max_ms': dev_max,
        'cpu_cores': cpu_s / window_s,
        'latency_p50_ms': lat50,
        'latency_p99_ms': lat99,
        'latency_max_ms': lat_max,
    }


def measure_node(command: list[str], params_file: str, rate: float, duration: float,
                 warmup: float, executor: Optional[str] = None,
                 avoid_domains: Sequence[int] = (), start_timeout: float = 30.0,
                 extra_args: Sequence[str] = (),
                 float_topics: Sequence[str] = FLOAT_TOPICS, typed: bool = False,
                 feed: Optional[Callable[[Any], Any]] = None) -> dict[str, Any]:
    """Start one node process, record it (joint_states, ``float_topics``); its figures."""
    args = list(command) + ['--ros-args', '--params-file', params_file,
                            '-p', f'publish_rate:={float(rate)!r}']
    if executor is not None:
        args += ['-p', f'executor:={executor}']
    args += list(extra_args)
    return measure_process(args, rate, duration, warmup, avoid_domains, start_timeout,
                           float_topics, typed, feed)


def measure_process(args: list[str], rate: float, duration: float, warmup: float,
                    avoid_domains: Sequence[int] = (), start_timeout: float = 30.0,
                    float_topics: Sequence[str] = FLOAT_TOPICS, typed: bool = False,
                    feed: Optional[Callable[[Any], Any]] = None) -> dict[str, Any]:
    """
    Start the process ``args`` (any publisher of the state topics), record it; its figures.

    ``typed``: the recorder's subscriptions deserialise every message (else raw bytes).
    ``feed(node)``: started on the recorder's node before the process, an input source
    with ``sent`` (the stamps it published) and ``close()``; the run then also reports
    ``matched_fraction``, the JointStates of the window stamped with a sent stamp, and
    ``input_rate_hz``, what the source sent per second in the window.
    """
    domain = random_domain_id(avoid_domains)
    recorder = source = process = None
    result: dict[str, Any] = {'domain_id': domain, 'command': args,
                              'subscriber': 'typed' if typed else 'raw'}
    log = tempfile.TemporaryFile(mode='w+')  # a pipe could fill and block the node
    try:
        # Ctrl-C waits until what is started is held (the finally block stops it): a
        # half-built recorder (its executor thread) or an unheld child would outlive us.
        with STOP.deferred():
            recorder = Recorder(domain)
            stream = StateStream(recorder, float_topics, typed=typed)
            source = None if feed is None else feed(recorder.node)
            recorder.start()
            process = subprocess.Popen(args, env=ros_environment(domain),
                                       stdout=subprocess.DEVNULL, stderr=log, text=True)
        wait_for_every_topic(stream, process, start_timeout)
        stream.check()
        time.sleep(warmup)
        stream.restart()
        result.update(_record_window(process, stream, source, rate, duration))
    except RuntimeError as error:
        result['error'] = str(error)
    finally:
        with STOP.deferred():  # Ctrl-C stops the bench after the node, never before
            if source is not None:
                source.close()
            if recorder is not None:
                recorder.close()
            if process is not None:
                stop_process(process)
            log.seek(0)
            result['stderr_tail'] = log.read()[-2000:]
            log.close()
    return result


def wait_for_every_topic(stream: StateStream, process: subprocess.Popen, timeout: float,
                         others: Optional[dict[str, subprocess.Popen]] = None) -> None:
    """Wait until every topic of ``stream`` delivered; raise if ``process`` exits first."""
    deadline = time.monotonic() + timeout
    while silent := stream.silent_topics():
        if process.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError('the node published nothing on ' + ', '.join(silent))
        for name, other in (others or {}).items():
            if other.poll() is not None:
                raise RuntimeError(f'the {name} exited ({other.returncode})')
        time.sleep(0.02)


def stop_process(process: subprocess.Popen) -> None:
    """Stop ``process`` as Ctrl-C does (SIGINT), killing it after 10 s."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=10.0)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def _record_window(process: subprocess.Popen, stream: StateStream, source: Any, rate: float,
                   duration: float) -> dict[str, Any]:
    """Record ``duration`` seconds of ``stream`` and the CPU times; the run's figures."""
    sent_start = 0 if source is None else len(source.sent)
    cpu_start = process_cpu_seconds(process.pid)
    machine_start = machine_busy_seconds()
    own_start = time.process_time()
    start = time.monotonic()
    time.sleep(duration)
    cpu_end = process_cpu_seconds(process.pid)
    machine_end = machine_busy_seconds()
    own_end = time.process_time()
    window = time.monotonic() - start
    joint_states, counts = stream.stop()
    if process.poll() is not None:
        raise RuntimeError(f'the node exited during the measurement ({process.returncode})')
    result = summarise(rate, window, joint_states, counts, cpu_end - cpu_start, stream.topics)
    if source is not None:
        result['matched_fraction'] = sum(stamp in source.sent for _, stamp in
                                         joint_states) / max(1, len(joint_states))
        result['input_rate_hz'] = (len(source.sent) - sent_start) / window
    result['subscriber_cpu_cores'] = (own_end - own_start) / window
    result['other_load_cores'] = max(0.0, (machine_end - machine_start) - (
        cpu_end - cpu_start) - (own_end - own_start)) / window
    return result


class Runs:
    """The node runs of a section, in order, and the domains they used (one each)."""

    def __init__(self) -> None:
        self.nodes: list[dict[str, Any]] = []
        self.used: list[int] = []

    def keep(self, result: dict[str, Any], name: str, rate: float,
             executor: Optional[str] = None) -> dict[str, Any]:
        """Label ``result`` (node, rate, executor), keep it, and return it."""
        self.used.append(result['domain_id'])
        result.update({'node': name, 'rate': rate, 'executor': executor})
        self.nodes.append(result)
        return result

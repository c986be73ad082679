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
One soak run: start the node (and the flood), sample it after the warm-up, stop it all.

The node runs in its own process on a random localhost-only ``ROS_DOMAIN_ID``; this
process subscribes to all its state topics (raw, nothing deserialised: a
:class:`~iscm_ros.tools.bench.recorder.Recorder`) and every ``sample_period`` seconds
records the node's RSS, its traced heap (:mod:`.heap`), the JointStates received, the
ticks missing from their stamps (:class:`TickCounter`) and the node's CPU.
"""

from __future__ import annotations

from contextlib import ExitStack
import json
import math
import os
import subprocess
import tempfile
import time
from typing import Optional, Sequence

from iscm_ros.interface import FLOAT_TOPICS
from iscm_ros.tools.bench.cpu import process_cpu_seconds
from iscm_ros.tools.bench.files import ros_environment
from iscm_ros.tools.bench.node_run import stop_process, wait_for_every_topic
from iscm_ros.tools.bench.recorder import Recorder, stamp_of, StateStream
from iscm_ros.tools.bench.soak.flood import flood_command, flood_recording
from iscm_ros.tools.bench.soak.heap import (HEAP_PERIOD_ENV, HEAP_REPORT_ENV, HeapReportReader,
                                            SNAPSHOT_SIGNAL, traced_node_command)
from iscm_ros.tools.bench.soak.result import SoakResult, SoakSample
from iscm_ros.tools.bench.soak.targets import ISCM_TARGET, SoakTarget
from iscm_ros.tools.recording import write_recording
from iscm_ros.tools.ros_env import random_domain_id


class TickCounter(StateStream):
    """Counts the messages and the periods missing between JointState stamps; keeps none."""

    def __init__(self, recorder: Recorder, rate_hz: float,
                 float_topics: Sequence[str] = FLOAT_TOPICS) -> None:
        super().__init__(recorder, float_topics, keep=False)
        self.missed_ticks = 0
        self._period_ns = 1e9 / rate_hz
        self._last_stamp_ns: Optional[int] = None

    def on_joint_state(self, receipt_ns: int, data: bytes) -> None:
        """Count the periods between this stamp and the last one, less one."""
        stamp = stamp_of(data)
        if self._last_stamp_ns is not None:
            self.missed_ticks += max(0, round((stamp - self._last_stamp_ns)
                                              / self._period_ns) - 1)
        self._last_stamp_ns = stamp

    def restart(self) -> None:
        """Count from zero (after the warm-up); the next gap is measured from the last stamp."""
        super().restart()
        self.missed_ticks = 0


def rss_kib(pid: int) -> int:
    """Return the resident set size of process ``pid`` [KiB] (``VmRSS``)."""
    with open(f'/proc/{pid}/status', encoding='ascii') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    raise RuntimeError(f'no VmRSS for process {pid}')


def _sleep_until(deadline: float, process: subprocess.Popen,
                 flood: Optional[subprocess.Popen] = None) -> None:
    while (left := deadline - time.monotonic()) > 0.0:
        if process.poll() is not None:
            raise RuntimeError(f'the node exited during the soak ({process.returncode})')
        if flood is not None and flood.poll() is not None:
            raise RuntimeError(f'the flood exited during the soak ({flood.returncode})')
        time.sleep(min(left, 0.2))


def _wait_for_file(path: str, process: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not os.path.exists(path):
        if process.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f'the traced node wrote no {os.path.basename(path)} snapshot')
        time.sleep(0.1)


def node_arguments(command: Sequence[str], target: SoakTarget, rate_hz: float,
                   params_file: Optional[str]) -> list[str]:
    """Return the node's command line: ``command``, its parameters, ``publish_rate``."""
    args = list(command) + ['--ros-args']
    if params_file is not None:
        args += ['--params-file', params_file]
    for name, value in target.parameters:
        args += ['-p', f'{name}:={value}']
    if target.flood_joint is None:
        args += ['-p', f'publish_rate:={float(rate_hz)!r}']
    return args


class _Soak:
    """The processes, files and subscriptions of one soak run (:func:`run_soak`)."""

    def __init__(self, result: SoakResult, target: SoakTarget, stack: ExitStack,
                 sample_period: float, trace_heap: bool) -> None:
        self.result, self.target = result, target
        self.domain = random_domain_id()
        self.env = ros_environment(self.domain)
        self.workdir = stack.enter_context(tempfile.TemporaryDirectory(prefix='iscm-soak-'))
        self.report_path = os.path.join(self.workdir, 'heap')
        self.env[HEAP_REPORT_ENV] = self.report_path
        self.env[HEAP_PERIOD_ENV] = repr(min(sample_period, 1.0))
        self.heap = HeapReportReader(self.report_path) if trace_heap else None
        recorder = Recorder(self.domain, 'iscm_soak_counter')
        self.counter = TickCounter(recorder, result.rate_hz, target.float_topics)
        recorder.start()
        stack.callback(recorder.close)
        # Files, not pipes: a pipe could fill and block the node.
        self.log = stack.enter_context(tempfile.TemporaryFile(mode='w+'))
        self.flood_log = stack.enter_context(tempfile.TemporaryFile(mode='w+'))
        self.process: Optional[subprocess.Popen] = None
        self.flood: Optional[subprocess.Popen] = None

    def start(self, start_timeout: float) -> None:
        """Start the node (and the flood); wait until every topic delivered."""
        self.process = subprocess.Popen(self.result.command, env=self.env,
                                        stdout=subprocess.DEVNULL, stderr=self.log)
        if self.target.flood_joint is not None:
            recording_path = os.path.join(self.workdir, 'flood.csv')
            write_recording(recording_path, flood_recording(self.result.rate_hz))
            self.flood = subprocess.Popen(
                flood_command(recording_path, self.target.flood_joint, start_timeout),
                env=self.env, stdout=self.flood_log, stderr=subprocess.STDOUT)
        wait_for_every_topic(self.counter, self.process, start_timeout,
                             {'flood': self.flood} if self.flood else None)
        self.counter.check()

    def warm_up(self, warmup_s: float, warmup_messages: int) -> None:
        """Wait ``warmup_s`` and until ``warmup_messages`` JointStates arrived."""
        _sleep_until(time.monotonic() + warmup_s, self.process, self.flood)
        while self.counter.counts[0] < warmup_messages:
            _sleep_until(time.monotonic() + 0.1, self.process, self.flood)

    def snapshot(self, suffix: str) -> None:
        """Ask the traced node for a tracemalloc snapshot; wait for its file."""
        self.process.send_signal(SNAPSHOT_SIGNAL)
        _wait_for_file(self.report_path + suffix, self.process, timeout=120.0)

    def sample(self, seconds: float, sample_period: float) -> None:
        """Append a sample every ``sample_period`` for ``seconds`` to the result."""
        self.counter.restart()
        start = time.monotonic()
        cpu_start = process_cpu_seconds(self.process.pid)
        for k in range(int(math.floor(seconds / sample_period)) + 1):
            _sleep_until(start + k * sample_period, self.process, self.flood)
            traced = self.heap.poll() if self.heap is not None else None
            self.result.samples.append(SoakSample(
                time.monotonic() - start, rss_kib(self.process.pid),
                traced[0] if traced else None, traced[1] if traced else None,
                self.counter.counts[0], self.counter.missed_ticks,
                process_cpu_seconds(self.process.pid) - cpu_start))
        self.result.topic_messages = dict(zip(self.counter.topics, self.counter.counts))
        self.result.load_average = os.getloadavg()

    def stop(self) -> None:
        """Stop the flood and the node; keep the tails of their output."""
        if self.flood is not None:
            stop_process(self.flood)
            self.flood_log.seek(0)
            self.result.flood_summary = self.flood_log.read().strip()[-2000:]
        if self.process is not None:
            stop_process(self.process)
        self.log.seek(0)
        self.result.stderr_tail = self.log.read()[-2000:]


def run_soak(seconds: float, rate_hz: float = 1000.0, warmup_s: float = 30.0,
             sample_period: float = 1.0, trace_heap: bool = True, top_frames: bool = False,
             frames: int = 1, command: Optional[Sequence[str]] = None,
             params_file: Optional[str] = None, start_timeout: float = 30.0,
             warmup_messages: int = 0, target: SoakTarget = ISCM_TARGET) -> SoakResult:
    """
    Run ``target`` for ``warmup_s`` + ``seconds`` with a subscriber; sample it.

    ``rate_hz`` is the node's ``publish_rate``, or for a target driven by a flood
    (``target.flood_joint``) the flood's input rate (the node's ``publish_rate`` is then
    left as configured).  The warm-up lasts ``warmup_s`` and until ``warmup_messages``
    JointStates have arrived (e.g. until a buffer of the node that fills per tick is full,
    on a slow machine too).

    ``frames`` is the depth of the call stacks tracemalloc records (the top growth is
    grouped by stack when > 1).  ``command`` replaces the node command (default:
    :func:`~.heap.traced_node_command` when ``trace_heap``, else the installed node); a
    traced command must run :func:`~.heap.node_with_heap_reports`.  Errors are returned
    in :attr:`SoakResult.error`.
    """
    if command is None:
        command = (traced_node_command(frames, target) if trace_heap
                   else target.installed_command())
    flooded = target.flood_joint is not None
    result = SoakResult(seconds, rate_hz, warmup_s,
                        node_arguments(command, target, rate_hz, params_file), target.name,
                        rate_hz if flooded else None, topics=list(target.topics))
    with ExitStack() as stack:
        soak = _Soak(result, target, stack, sample_period, trace_heap)
        try:
            soak.start(start_timeout)
            soak.warm_up(warmup_s, warmup_messages)
            if top_frames:  # the reference snapshot's own memory stays out of the slope
                soak.snapshot('.reference')
            soak.sample(seconds, sample_period)
            if top_frames:
                soak.snapshot('.top')
                with open(soak.report_path + '.top', encoding='utf-8') as stream:
                    result.top_growth = json.load(stream)
        except (RuntimeError, OSError) as error:
            result.error = str(error)
        finally:
            soak.stop()
    return result

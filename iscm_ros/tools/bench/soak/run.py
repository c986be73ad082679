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
Soak: a node at a high rate for a long run, its memory sampled to show whether it stays flat.

Three targets (``--soak-node``, ``--soak-drive-flood``; :data:`TARGETS`):

* ``iscm_node``: its fixed loop, ``publish_rate`` ticks a second on the node clock;
* ``macpherson_node``: its shaker-rig loop, the same way;
* ``iscm_node_flood``: iscm_node with ``drive.mode:=joint_state`` on the crank joint, driven
  by a JointState flood on ``drive_joint_states`` (default 10 kHz) from an
  :mod:`iscm-replay <iscm_ros.tools.replay>` process playing one crank revolution a second
  in a loop, every sample stamped on the flood's grid.  The node publishes once per
  accepted sample, stamped with its stamp, so the gaps in its output stamps count the
  input samples it never published (dropped by its depth-1 subscription, or refused).

The node runs in its own process (its ``main``, unchanged) on a random localhost-only
``ROS_DOMAIN_ID``; this process subscribes to all its state topics (raw, nothing
deserialised; the topic lists are :mod:`iscm_ros.interface`'s) and, every
``sample_period`` seconds, records

* RSS of the node process (``VmRSS`` of ``/proc/<pid>/status``);
* the node's Python heap: the node process is started with ``-X tracemalloc`` and a reporter
  thread (:func:`node_with_heap_reports`) that appends ``tracemalloc.get_traced_memory()``
  to a file.  The heap cannot be read from outside a process, and the node itself stays
  unchanged; tracemalloc's own tables (``tracemalloc.get_tracemalloc_memory()``) are
  recorded too, as they are part of the traced process's RSS;
* JointState messages received and missed ticks: gaps in the JointState stamps longer
  than one period (of ``publish_rate``, or of the flood), counted in periods;
* CPU of the node process (utime + stime of ``/proc/<pid>/stat``, all its threads).

After the warm-up the slopes are Theil-Sen estimates (the median of the pairwise slopes:
one allocator step or a garbage collection does not tilt them).  With ``top_frames`` the
node takes a tracemalloc snapshot at the end of the warm-up and one at the end; the
largest growths between them, by source line, are reported.

Tracing has a price: every allocation is recorded, so the traced node takes more CPU,
misses more ticks on a busy machine, and its RSS carries tracemalloc's tables.
``trace_heap=False`` (``--rss-only``) runs the installed node as users start it,
for the RSS, CPU and missed ticks a user gets; the traced run is for the heap.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import importlib
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
from typing import Any, Callable, Optional, Sequence

from iscm_ros.interface import (DEFAULT_JOINT_NAMES, FLOAT_TOPICS, JOINT_STATES_TOPIC,
                                MACPHERSON_FLOAT_TOPICS, MAX_PUBLISH_RATE)
from iscm_ros.tools.bench.cpu import process_cpu_seconds
from iscm_ros.tools.bench.files import node_command
from iscm_ros.tools.bench.node_run import stop_process
from iscm_ros.tools.bench.recorder import check_stamp_offset, stamp_of
from iscm_ros.tools.bench.suspension import macpherson_command
from iscm_ros.tools.recording import Recording, write_recording
from iscm_ros.tools.ros_env import isolated_environment, random_domain_id
import numpy as np

#: Environment of the traced node process: where it appends its heap samples, how often.
HEAP_REPORT_ENV = 'ISCM_SOAK_HEAP_REPORT'
HEAP_PERIOD_ENV = 'ISCM_SOAK_HEAP_PERIOD'
#: Signal asking the traced node for a tracemalloc snapshot (the first: the reference).
SNAPSHOT_SIGNAL = signal.SIGUSR1
#: Most samples a slope is estimated from (Theil-Sen costs O(n^2)).
_SLOPE_POINTS = 600
PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: Default input rate of the JointState flood [Hz] (issue 11: "a 10 kHz flood").
FLOOD_RATE_HZ = 10000.0
#: The flood turns the crank once a second: one revolution, looped without a seam.
FLOOD_REVOLUTION_S = 1.0


@dataclass(frozen=True)
class SoakTarget:
    """What a soak starts and listens to: a node, its topics, its drive."""

    name: str
    node_module: str
    float_topics: tuple[str, ...]
    installed_command: Callable[[], list[str]]
    #: ``-p name:=value`` of the node besides ``publish_rate``.
    parameters: tuple[tuple[str, str], ...] = ()
    #: The JointState name a flood on ``drive_joint_states`` drives (None: the node's clock).
    flood_joint: Optional[str] = None

    @property
    def topics(self) -> tuple[str, ...]:
        """Return the state topics of one tick, JointState first."""
        return (JOINT_STATES_TOPIC,) + self.float_topics


ISCM_TARGET = SoakTarget('iscm_node', 'iscm_ros.node.iscm_node', FLOAT_TOPICS, node_command)
TARGETS = {target.name: target for target in (
    ISCM_TARGET,
    SoakTarget('macpherson_node', 'iscm_ros.node.macpherson_node', MACPHERSON_FLOAT_TOPICS,
               macpherson_command),
    SoakTarget('iscm_node_flood', ISCM_TARGET.node_module, FLOAT_TOPICS, node_command,
               parameters=(('drive.mode', 'joint_state'), ('drive.joint', DEFAULT_JOINT_NAMES[0])),
               flood_joint=DEFAULT_JOINT_NAMES[0]),
)}
#: The targets ``--soak-node`` names (the flood is ``--soak-drive-flood``).
NODE_TARGETS = ('iscm_node', 'macpherson_node')


# --- inside the traced node process ---------------------------------------------------------
class HeapReporter(threading.Thread):
    """Appends ``monotonic_ns traced_bytes tracemalloc_bytes`` lines; answers snapshots."""

    def __init__(self, path: str, period: float, top: int = 15) -> None:
        super().__init__(name='iscm-soak-heap', daemon=True)
        self._path = path
        self._period = period
        self._top = top
        self._snapshot_requested = threading.Event()
        self._reference: Optional[tracemalloc.Snapshot] = None

    def request_snapshot(self, signum: int = 0, frame: Any = None) -> None:
        """Signal handler: take a snapshot at the next sample."""
        self._snapshot_requested.set()

    def run(self) -> None:
        """Sample until the process ends."""
        with open(self._path, 'a', encoding='ascii') as stream:
            while True:
                if self._snapshot_requested.wait(self._period):
                    self._snapshot_requested.clear()
                    self._snapshot()
                traced, _ = tracemalloc.get_traced_memory()
                stream.write(f'{time.monotonic_ns()} {traced} '
                             f'{tracemalloc.get_tracemalloc_memory()}\n')
                stream.flush()

    def _snapshot(self) -> None:
        # The snapshots' own objects are traced too: leave this module and tracemalloc out.
        snapshot = tracemalloc.take_snapshot().filter_traces((
            tracemalloc.Filter(False, tracemalloc.__file__),
            tracemalloc.Filter(False, __file__)))
        if self._reference is None:
            self._reference = snapshot
            open(self._path + '.reference', 'w').close()  # its own objects are in the heap now
            return
        # By source line; with -X tracemalloc=N > 1, by the whole call stack to it.
        key = 'traceback' if tracemalloc.get_traceback_limit() > 1 else 'lineno'
        growth = [{'where': ' <- '.join(str(frame) for frame in reversed(stat.traceback)),
                   'size_diff': stat.size_diff, 'count_diff': stat.count_diff,
                   'size': stat.size}
                  for stat in snapshot.compare_to(self._reference, key)[:self._top]]
        with open(self._path + '.top.part', 'w', encoding='utf-8') as stream:
            json.dump(growth, stream)
        os.replace(self._path + '.top.part', self._path + '.top')  # seen whole or not at all


def node_with_heap_reports(node_module: str = ISCM_TARGET.node_module) -> int:
    """Run ``node_module.main`` (arguments from ``sys.argv``) with a :class:`HeapReporter`."""
    if not tracemalloc.is_tracing():
        tracemalloc.start()
    reporter = HeapReporter(os.environ[HEAP_REPORT_ENV],
                            float(os.environ.get(HEAP_PERIOD_ENV, '1.0')))
    signal.signal(SNAPSHOT_SIGNAL, reporter.request_snapshot)
    reporter.start()
    return importlib.import_module(node_module).main()


def traced_node_command(frames: int = 1, target: SoakTarget = ISCM_TARGET) -> list[str]:
    """Return the command of ``target``'s node traced by tracemalloc (``frames`` deep)."""
    return [sys.executable, '-X', f'tracemalloc={frames}', '-c',
            'import sys; from iscm_ros.tools.soak import node_with_heap_reports; '
            f'sys.exit(node_with_heap_reports({target.node_module!r}))']


def flood_recording(rate_hz: float) -> Recording:
    """Return one crank revolution in :data:`FLOOD_REVOLUTION_S` sampled at ``rate_hz``."""
    count = max(2, round(rate_hz * FLOOD_REVOLUTION_S))
    steps = np.arange(count, dtype=np.float64)
    return Recording('crank_angle', steps / rate_hz, steps * (2.0 * math.pi / count))


def flood_command(path: str, joint: str, wait_s: float) -> list[str]:
    """Return the command of the flood: ``iscm-replay`` of ``path``, looped."""
    return [sys.executable, '-m', 'iscm_ros.tools.replay', path, '--joint', joint, '--loop',
            '--wait-subscribers', repr(wait_s)]


# --- in this process -------------------------------------------------------------------------
class StreamCounter:
    """Raw subscriptions to a node's state topics on their own context and thread."""

    def __init__(self, domain_id: int, rate_hz: float,
                 float_topics: Sequence[str] = FLOAT_TOPICS) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.experimental import EventsExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node('iscm_soak_counter', context=self.context)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.topics = (JOINT_STATES_TOPIC,) + tuple(float_topics)
        self.counts = [0] * len(self.topics)
        self.missed_ticks = 0
        self.first_joint_state: Optional[bytes] = None
        self._last_stamp_ns: Optional[int] = None
        period_ns = 1e9 / rate_hz

        def joint_state(data: bytes) -> None:
            stamp = stamp_of(data)
            if self._last_stamp_ns is None:
                self.first_joint_state = data
            else:
                self.missed_ticks += max(0, round((stamp - self._last_stamp_ns) / period_ns) - 1)
            self._last_stamp_ns = stamp
            self.counts[0] += 1

        self.node.create_subscription(JointState, JOINT_STATES_TOPIC, joint_state, qos, raw=True)
        for index, topic in enumerate(float_topics, start=1):
            def count(data: bytes, index: int = index) -> None:
                self.counts[index] += 1
            self.node.create_subscription(Float64, topic, count, qos, raw=True)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        # spin_once: rclpy 7.1's EventsExecutor.spin() runs no timer, and every call of its
        # spin_until_future_complete() leaves 24 B behind (this very soak shows it).
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def restart(self) -> None:
        """Count from zero (after the warm-up); the next gap is measured from the last stamp."""
        self.counts = [0] * len(self.topics)
        self.missed_ticks = 0

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


def rss_kib(pid: int) -> int:
    """Return the resident set size of process ``pid`` [KiB] (``VmRSS``)."""
    with open(f'/proc/{pid}/status', encoding='ascii') as stream:
        for line in stream:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    raise RuntimeError(f'no VmRSS for process {pid}')


class HeapReportReader:
    """Reads the newest complete line of a :class:`HeapReporter` file."""

    def __init__(self, path: str) -> None:
        self._path = path
        self._offset = 0
        self.latest: Optional[tuple[int, int]] = None  # (traced bytes, tracemalloc bytes)

    def poll(self) -> Optional[tuple[int, int]]:
        """Return the newest (traced bytes, tracemalloc's own bytes), None before any."""
        try:
            with open(self._path, encoding='ascii') as stream:
                stream.seek(self._offset)
                text = stream.read()
        except FileNotFoundError:
            return self.latest
        complete = text[:text.rfind('\n') + 1]
        self._offset += len(complete)
        fields = complete.split()  # the last line's: monotonic_ns traced tracemalloc
        if len(fields) >= 3:
            self.latest = (int(fields[-2]), int(fields[-1]))
        return self.latest


def theil_sen_slope(times: Sequence[float], values: Sequence[float]) -> float:
    """Return the median of the pairwise slopes of ``values`` over ``times`` (NaN: < 2)."""
    t = np.asarray(times, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if t.size < 2:
        return math.nan
    if t.size > _SLOPE_POINTS:
        keep = np.linspace(0, t.size - 1, _SLOPE_POINTS).round().astype(np.int64)
        t, v = t[keep], v[keep]
    i, j = np.triu_indices(t.size, k=1)
    dt = t[j] - t[i]
    usable = dt > 0.0
    return float(np.median((v[j] - v[i])[usable] / dt[usable]))


@dataclass
class SoakSample:
    """One sample; times from the end of the warm-up [s], counts since then."""

    elapsed_s: float
    rss_kib: int
    heap_bytes: Optional[int]
    tracemalloc_bytes: Optional[int]
    messages: int
    missed_ticks: int
    cpu_s: float


@dataclass
class SoakResult:
    """What a soak measured (``samples`` after the warm-up) and its slopes."""

    seconds: float
    rate_hz: float
    warmup_s: float
    command: list[str]
    node: str = ISCM_TARGET.name
    #: Input rate of the JointState flood [Hz] (None: the node's clock drives it).
    flood_rate_hz: Optional[float] = None
    #: The flood's own summary line (rows published, how late).
    flood_summary: str = ''
    topics: list[str] = field(default_factory=lambda: list(ISCM_TARGET.topics))
    #: The machine's 1, 5 and 15 min load averages at the end of the measurement.
    load_average: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    samples: list[SoakSample] = field(default_factory=list)
    topic_messages: dict[str, int] = field(default_factory=dict)
    top_growth: list[dict[str, Any]] = field(default_factory=list)
    error: Optional[str] = None
    stderr_tail: str = ''

    @property
    def rss_slope_kib_per_h(self) -> float:
        """Return the slope of the RSS after the warm-up (Theil-Sen) [KiB/h]."""
        return 3600.0 * theil_sen_slope([s.elapsed_s for s in self.samples],
                                        [s.rss_kib for s in self.samples])

    @property
    def heap_slope_bytes_per_s(self) -> float:
        """Return the Theil-Sen slope of the traced heap after the warm-up [B/s] (NaN: none)."""
        traced = [s for s in self.samples if s.heap_bytes is not None]
        return theil_sen_slope([s.elapsed_s for s in traced], [s.heap_bytes for s in traced])

    @property
    def messages(self) -> int:
        """Return the JointState messages received after the warm-up."""
        return self.samples[-1].messages if self.samples else 0

    @property
    def missed_ticks(self) -> int:
        """Return the ticks missing from the JointState stream after the warm-up."""
        return self.samples[-1].missed_ticks if self.samples else 0

    @property
    def cpu_cores(self) -> float:
        """Return the node's CPU after the warm-up, as a fraction of one core."""
        if len(self.samples) < 2 or self.samples[-1].elapsed_s <= 0.0:
            return math.nan
        return self.samples[-1].cpu_s / self.samples[-1].elapsed_s

    def rows(self, count: int = 7) -> list[SoakSample]:
        """Return ``count`` samples evenly spread over the run (first and last included)."""
        if len(self.samples) <= count:
            return list(self.samples)
        picks = np.linspace(0, len(self.samples) - 1, count).round().astype(np.int64)
        return [self.samples[int(k)] for k in picks]

    def to_dict(self) -> dict[str, Any]:
        """Return everything as JSON-ready data, slopes included."""
        return {'node': self.node, 'seconds': self.seconds, 'rate_hz': self.rate_hz,
                'warmup_s': self.warmup_s, 'flood_rate_hz': self.flood_rate_hz,
                'flood_summary': self.flood_summary, 'topics': self.topics,
                'load_average': list(self.load_average),
                'command': self.command,
                'error': self.error,
                'rss_slope_kib_per_h': self.rss_slope_kib_per_h,
                'heap_slope_bytes_per_s': self.heap_slope_bytes_per_s,
                'messages': self.messages, 'missed_ticks': self.missed_ticks,
                'cpu_cores': self.cpu_cores,
                'topic_messages': self.topic_messages, 'top_growth': self.top_growth,
                'samples': [vars(sample) for sample in self.samples],
                'stderr_tail': self.stderr_tail}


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
    :func:`traced_node_command` when ``trace_heap``, else the installed node); a
    traced command must run :func:`node_with_heap_reports`.  Errors are returned in
    :attr:`SoakResult.error`.
    """
    if command is None:
        command = (traced_node_command(frames, target) if trace_heap
                   else target.installed_command())
    flooded = target.flood_joint is not None
    args = list(command) + ['--ros-args']
    if params_file is not None:
        args += ['--params-file', params_file]
    for name, value in target.parameters:
        args += ['-p', f'{name}:={value}']
    if not flooded:
        args += ['-p', f'publish_rate:={float(rate_hz)!r}']
    result = SoakResult(seconds, rate_hz, warmup_s, args, target.name,
                        rate_hz if flooded else None, topics=list(target.topics))
    domain = random_domain_id()
    env = isolated_environment(domain)
    env['PYTHONPATH'] = os.pathsep.join(  # python -c/-m must import this very package
        [PACKAGE_ROOT] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p])
    workdir = tempfile.TemporaryDirectory(prefix='iscm-soak-')
    report_path = os.path.join(workdir.name, 'heap')
    env[HEAP_REPORT_ENV] = report_path
    env[HEAP_PERIOD_ENV] = repr(min(sample_period, 1.0))
    heap = HeapReportReader(report_path) if trace_heap else None
    counter = StreamCounter(domain, rate_hz, target.float_topics)
    log = tempfile.TemporaryFile(mode='w+')  # a pipe could fill and block the node
    flood_log = tempfile.TemporaryFile(mode='w+')
    process = flood = None
    try:
        process = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=log)
        if flooded:
            recording_path = os.path.join(workdir.name, 'flood.csv')
            write_recording(recording_path, flood_recording(rate_hz))
            flood = subprocess.Popen(
                flood_command(recording_path, target.flood_joint, start_timeout), env=env,
                stdout=flood_log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + start_timeout
        while min(counter.counts) == 0:
            if process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError('the node published nothing on ' + ', '.join(
                    t for t, c in zip(counter.topics, counter.counts) if c == 0))
            if flood is not None and flood.poll() is not None:
                raise RuntimeError(f'the flood exited ({flood.returncode})')
            time.sleep(0.02)
        check_stamp_offset(counter.first_joint_state)
        _sleep_until(time.monotonic() + warmup_s, process, flood)
        while counter.counts[0] < warmup_messages:
            _sleep_until(time.monotonic() + 0.1, process, flood)
        if top_frames:  # the reference snapshot's own memory stays out of the slope
            process.send_signal(SNAPSHOT_SIGNAL)
            _wait_for_file(report_path + '.reference', process, timeout=120.0)
        counter.restart()
        start = time.monotonic()
        cpu_start = process_cpu_seconds(process.pid)
        for k in range(int(math.floor(seconds / sample_period)) + 1):
            _sleep_until(start + k * sample_period, process, flood)
            traced = heap.poll() if heap is not None else None
            result.samples.append(SoakSample(
                time.monotonic() - start, rss_kib(process.pid),
                traced[0] if traced else None, traced[1] if traced else None,
                counter.counts[0], counter.missed_ticks,
                process_cpu_seconds(process.pid) - cpu_start))
        result.topic_messages = dict(zip(counter.topics, counter.counts))
        result.load_average = os.getloadavg()
        if top_frames:
            process.send_signal(SNAPSHOT_SIGNAL)
            _wait_for_file(report_path + '.top', process, timeout=120.0)
            with open(report_path + '.top', encoding='utf-8') as stream:
                result.top_growth = json.load(stream)
    except (RuntimeError, OSError) as error:
        result.error = str(error)
    finally:
        if flood is not None:
            stop_process(flood)
            flood_log.seek(0)
            result.flood_summary = flood_log.read().strip()[-2000:]
        flood_log.close()
        counter.close()
        if process is not None:
            stop_process(process)
        log.seek(0)
        result.stderr_tail = log.read()[-2000:]
        log.close()
        workdir.cleanup()
    return result


# --- the table --------------------------------------------------------------------------------
def format_report(result: SoakResult) -> str:
    """Render a soak as plain text: the samples, the slopes, the counts, the top growth."""
    traced = bool(result.samples) and result.samples[0].heap_bytes is not None
    flooded = result.flood_rate_hz is not None
    # Flooded, a gap in the output stamps is an input sample the node never published.
    missed = 'unpublished inputs' if flooded else 'missed ticks'
    header = ['elapsed [s]', 'RSS [MiB]', 'messages', missed]
    if traced:
        header[2:2] = ['Python heap [MiB]', 'tracemalloc own [MiB]']
    lines = []
    for sample in result.rows():
        cells = [f'{sample.elapsed_s:.0f}', f'{sample.rss_kib / 1024:.2f}',
                 f'{sample.messages}', f'{sample.missed_ticks}']
        if traced:
            cells[2:2] = [f'{sample.heap_bytes / 2**20:.3f}',
                          f'{sample.tracemalloc_bytes / 2**20:.2f}']
        lines.append(cells)
    widths = [max(len(cells[i]) for cells in [header] + lines) for i in range(len(header))]
    drive = (f'driven by a {result.flood_rate_hz:g} Hz JointState flood' if flooded
             else f'at {result.rate_hz:g} Hz')
    out = [f'iscm soak: {result.node} ({" ".join(result.command[:1])}) {drive}, '
           f'{result.seconds:g} s after {result.warmup_s:g} s warm-up, '
           f'a subscriber on all {len(result.topics)} state topics; '
           f'Python {sys.version.split()[0]}']
    out += ['  '.join(c.rjust(w) for c, w in zip(cells, widths)) for cells in [header] + lines]
    if result.samples:
        first, last = result.samples[0], result.samples[-1]
        expected = last.elapsed_s * result.rate_hz
        out.append(f'RSS {first.rss_kib / 1024:.2f} -> {last.rss_kib / 1024:.2f} MiB, '
                   f'slope {result.rss_slope_kib_per_h:+.1f} KiB/h (Theil-Sen)')
        if traced:
            out.append(f'Python heap {first.heap_bytes / 1024:.1f} -> '
                       f'{last.heap_bytes / 1024:.1f} KiB, slope '
                       f'{result.heap_slope_bytes_per_s:+.2f} B/s '
                       f'({result.heap_slope_bytes_per_s * 3.6:+.1f} KiB/h)')
        out.append(f'messages {result.messages} JointState (min of all topics '
                   f'{min(result.topic_messages.values(), default=0)}; ~{expected:.0f} '
                   f'{"inputs offered" if flooded else "expected"}), {missed} '
                   f'{result.missed_ticks}; node CPU {result.cpu_cores:.3f} cores; load '
                   f'average {" ".join(f"{value:.2f}" for value in result.load_average)}')
    if result.flood_summary:
        out.append(f'flood: {result.flood_summary.splitlines()[-1]}')
    for growth in result.top_growth:
        out.append(f'  {growth["size_diff"]:+9d} B {growth["count_diff"]:+6d} blocks  '
                   f'{growth["where"]}')
    if result.error:
        out.append(f'ERROR: {result.error}; stderr: {result.stderr_tail.strip()[-300:]}')
    return '\n'.join(out)


# --- command line -----------------------------------------------------------------------------
def _positive(text: str) -> float:
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f'{text!r}: must be > 0')
    return value


def _rate(text: str) -> float:
    value = _positive(text)
    if value > MAX_PUBLISH_RATE:
        raise argparse.ArgumentTypeError(f'{text!r}: must be <= {MAX_PUBLISH_RATE:g} Hz')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the soak's argument parser (``iscm-bench --soak SECONDS ...``)."""
    parser = argparse.ArgumentParser(
        prog='iscm-bench --soak', description=__doc__.split('\n\n', 1)[0])
    parser.add_argument('--soak', type=_positive, required=True, metavar='SECONDS',
                        help='seconds measured after the warm-up')
    parser.add_argument('--soak-node', choices=NODE_TARGETS, default=ISCM_TARGET.name,
                        help='the node whose clock-driven loop is soaked (default '
                             f'{ISCM_TARGET.name}; macpherson_node: its shaker loop)')
    parser.add_argument('--soak-drive-flood', type=_positive, nargs='?', const=FLOOD_RATE_HZ,
                        default=None, metavar='HZ',
                        help='soak iscm_node in drive.mode joint_state instead, driven by a '
                             f'JointState flood on drive_joint_states at HZ (default '
                             f'{FLOOD_RATE_HZ:g})')
    parser.add_argument('--rate', type=_rate, default=None,
                        help='publish_rate of the node [Hz] (default 1000; not with '
                             '--soak-drive-flood)')
    parser.add_argument('--warmup', type=float, default=30.0,
                        help='seconds before the measurement (default 30)')
    parser.add_argument('--sample-period', type=_positive, default=1.0,
                        help='seconds between samples (default 1)')
    parser.add_argument('--rss-only', action='store_true',
                        help='run the installed node untraced; RSS only')
    parser.add_argument('--top', action='store_true',
                        help="list the Python heap's largest growths by source line")
    parser.add_argument('--frames', type=int, default=1,
                        help='call-stack depth of the traced allocations (default 1)')
    parser.add_argument('--params-file', default=None,
                        help='parameter file of the node (default: its defaults)')
    parser.add_argument('--json', action='store_true', help='print JSON instead of the table')
    return parser


def main(argv: Optional[list[str]] = None) -> int:
    """Run one soak; print its table; 1 when the measurement failed."""
    args = build_parser().parse_args(argv)
    conflict = None
    if args.top and args.rss_only:
        conflict = '--top needs the traced node (not --rss-only)'
    elif args.soak_drive_flood is not None and args.rate is not None:
        conflict = ("--rate is the clock loop's publish_rate; the flood's input rate is "
                    '--soak-drive-flood HZ')
    elif args.soak_drive_flood is not None and args.soak_node != ISCM_TARGET.name:
        conflict = f'--soak-drive-flood drives {ISCM_TARGET.name}, not {args.soak_node}'
    if conflict:
        print(f'iscm-bench --soak: {conflict}', file=sys.stderr)
        return 2
    if args.soak_drive_flood is not None:
        target, rate = TARGETS['iscm_node_flood'], args.soak_drive_flood
    else:
        target, rate = TARGETS[args.soak_node], args.rate or 1000.0
    result = run_soak(args.soak, rate, args.warmup, args.sample_period,
                      trace_heap=not args.rss_only, top_frames=args.top,
                      frames=args.frames, params_file=args.params_file, target=target)
    print(json.dumps(result.to_dict(), indent=2) if args.json else format_report(result))
    return 1 if result.error else 0


if __name__ == '__main__':
    sys.exit(main())

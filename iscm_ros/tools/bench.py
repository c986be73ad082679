"""
iscm-bench: how fast the kinematics and iscm_node are, in one table.

One run measures

1. the kinematics: :func:`~iscm_ros.kinematics.solve_state` per state (scalar),
   :func:`~iscm_ros.kinematics.solve_states` throughput over 10^6 samples, and
   the numerical :class:`~iscm_ros.kinematics.multibody.MultibodySolver` (warm) per state
   as the reference the closed form is compared with;
2. iscm_node, started in its own process exactly as users start it (the
   executable, ``--ros-args --params-file config/iscm.yaml -p
   publish_rate:=...``), once per executor and publish rate, each run on its
   own random ``ROS_DOMAIN_ID`` with localhost-only discovery;
3. the straightforward baseline node of :mod:`iscm_ros.tools.bench_baseline`,
   measured the same way, so every node figure also reads as a ratio.

A node run: this process subscribes to all seven topics (its own rclpy
context, an EventsExecutor thread, raw subscriptions: the CDR bytes are not
deserialised, the JointState stamp is read from its fixed offset), waits for
every topic to deliver, lets a warm-up pass, then records for ``--duration``
seconds:

* achieved rate: messages received per second on each topic (the table shows
  the slowest of the seven) against the nominal rate;
* period deviation: ``|stamp[i+1] - stamp[i] - 1/rate|`` over the received
  JointState stamps (p50, p99, max);
* CPU: utime + stime of the node process from ``/proc/<pid>/stat`` over the
  window, as a fraction of one core (all its threads, DDS ones included);
* latency: receipt time (``time.time_ns()`` in the subscriber callback)
  minus the JointState header stamp (p50, p99).

Targets are printed as PASS/FAIL; they never change the exit status unless
``--strict`` is given.  Exit status 1 means a measurement could not be made.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import timeit
from typing import Any, Callable, Optional, Sequence

from iscm_ros.interface import (EXECUTORS, FLOAT_TOPICS, JOINT_STATES_TOPIC, MAX_PUBLISH_RATE,
                                STATE_TOPICS)
from iscm_ros.tools.ros_env import find_node_executable, isolated_environment, random_domain_id
import numpy as np

#: CDR: 4-byte encapsulation header, then header.stamp (int32 sec, uint32 nanosec).
_STAMP = struct.Struct('<iI')
_STAMP_OFFSET = 4
VECTOR_SAMPLES = 1_000_000
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))


# --- where things are ---------------------------------------------------------------------
def node_command() -> list[str]:
    """Return the iscm_node command: the installed executable, else ``python -m``."""
    found = find_node_executable()
    return [found] if found else [sys.executable, '-m', 'iscm_ros.node.iscm_node']


def baseline_command() -> list[str]:
    """Return the baseline node command."""
    return [sys.executable, '-m', 'iscm_ros.tools.bench_baseline']


def default_params_file() -> str:
    """Find config/iscm.yaml of this source tree, else of the installed package share."""
    candidates = [os.path.join(os.path.dirname(PACKAGE_DIR), 'config', 'iscm.yaml')]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(os.path.join(get_package_share_directory('iscm_ros'),
                                       'config', 'iscm.yaml'))
    except Exception:  # not in an ament index: fall through to the prefix
        pass
    candidates.append(os.path.join(sys.prefix, 'share', 'iscm_ros', 'config', 'iscm.yaml'))
    for candidate in candidates:
        if os.path.isfile(candidate):
            return candidate
    raise FileNotFoundError('config/iscm.yaml not found: pass --params-file')


def machine_info() -> dict[str, Any]:
    """Describe this machine: CPU count, CPU model, Python and RMW."""
    model = 'unknown'
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as stream:
            for line in stream:
                if line.startswith('model name'):
                    model = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:
        cpus = os.cpu_count() or 0
    try:
        from rclpy.utilities import get_rmw_implementation_identifier
        rmw = get_rmw_implementation_identifier()
    except Exception:
        rmw = 'unknown'
    return {'nproc': cpus, 'cpu_model': model, 'python': sys.version.split()[0], 'rmw': rmw}


# --- kinematics -----------------------------------------------------------------------------
def _best_time(function: Callable[[], Any], number: int, repeat: int) -> float:
    """Return the best seconds per call over ``repeat`` rounds of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def bench_kinematics(geometry: Any = None, crank_velocity: float = 15.0) -> dict[str, float]:
    """Time the ISCM state: scalar, vectorised and numerical."""
    from iscm_ros.kinematics import Geometry
    from iscm_ros.kinematics import solve_state, solve_states
    from iscm_ros.kinematics.multibody import MultibodySolver

    geometry = geometry or Geometry()
    angles = [0.001 * k for k in range(1000)]

    def scalar() -> None:
        for angle in angles:
            solve_state(geometry, angle, crank_velocity, 0.0)

    scalar_s = _best_time(scalar, number=10, repeat=5) / len(angles)

    samples = np.linspace(0.0, 200.0 * math.pi, VECTOR_SAMPLES)
    solve_states(geometry, samples[:1000], crank_velocity, 0.0)  # first-call costs
    vector_s = _best_time(lambda: solve_states(geometry, samples, crank_velocity, 0.0),
                          number=1, repeat=5)

    solver = MultibodySolver(geometry)
    step = crank_velocity / 1000.0  # consecutive 1 kHz samples: the warm-start case
    solver.solve(0.0, crank_velocity, 0.0)
    position = [0.0]

    def numerical() -> None:
        position[0] += step
        solver.solve(position[0], crank_velocity, 0.0)

    numerical_s = _best_time(numerical, number=100, repeat=5)
    return {
        'scalar_us': scalar_s * 1e6,
        'vectorised_states_per_s': VECTOR_SAMPLES / vector_s,
        'numerical_us': numerical_s * 1e6,
        'numerical_over_scalar': numerical_s / scalar_s,
    }


# --- one node run ---------------------------------------------------------------------------
def process_cpu_seconds(pid: int) -> float:
    """Return utime + stime of process ``pid`` (all threads) [s]."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as stream:
        fields = stream.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def machine_busy_seconds() -> float:
    """Return the CPU seconds all processes of the machine spent busy so far (/proc/stat)."""
    with open('/proc/stat', encoding='ascii') as stream:
        fields = [int(v) for v in stream.readline().split()[1:]]
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    # guest time is already counted in user: leave it out of the sum.
    return (sum(fields[:8]) - idle) / os.sysconf('SC_CLK_TCK')


def ros_environment(domain_id: int) -> dict[str, str]:
    """Return the environment of a node process on its own localhost-only domain."""
    env = isolated_environment(domain_id)
    # ``python -m iscm_ros...`` must import this very package.
    root = os.path.dirname(PACKAGE_DIR)
    env['PYTHONPATH'] = os.pathsep.join(
        [root] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p])
    return env


class Recorder:
    """Raw subscriptions to the seven topics in this process, on its own context."""

    def __init__(self, domain_id: int) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node('iscm_bench_recorder', context=self.context)
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.recording = True
        self.joint_states: list[tuple[int, bytes]] = []
        self.counts = [0] * len(STATE_TOPICS)
        clock = time.time_ns

        def joint_state(data: bytes) -> None:
            if self.recording:
                self.joint_states.append((clock(), data))
                self.counts[0] += 1

        self.node.create_subscription(JointState, JOINT_STATES_TOPIC, joint_state, qos, raw=True)
        for index, topic in enumerate(FLOAT_TOPICS, start=1):
            def count(data: bytes, index: int = index) -> None:
                if self.recording:
                    self.counts[index] += 1
            self.node.create_subscription(Float64, topic, count, qos, raw=True)
        try:
            from rclpy.experimental import EventsExecutor
            self.executor = EventsExecutor(context=self.context)
        except ImportError:  # older rclpy
            from rclpy.executors import SingleThreadedExecutor
            self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        # Bounded slices on a future that never completes: the callbacks run from C++
        # without a return to Python each (rclpy 7.1's unbounded spin() busy-spins).
        from rclpy.task import Future
        never = Future()
        while self._running and self.context.ok():
            self.executor.spin_until_future_complete(never, timeout_sec=0.05)

    def restart(self) -> None:
        """Forget everything received so far and record afresh."""
        self.recording = False
        self.joint_states = []
        self.counts = [0] * len(STATE_TOPICS)
        self.recording = True

    def stop(self) -> tuple[list[tuple[int, bytes]], list[int]]:
        """Stop recording; return the JointState (receipt ns, CDR) pairs and topic counts."""
        self.recording = False
        return self.joint_states, list(self.counts)

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


def stamp_of(data: bytes) -> int:
    """Return header.stamp [ns] of a CDR-serialised JointState."""
    sec, nanosec = _STAMP.unpack_from(data, _STAMP_OFFSET)
    return sec * 1_000_000_000 + nanosec


def _check_stamp_offset(data: bytes) -> None:
    """Raise unless :func:`stamp_of` agrees with a full deserialisation."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    stamp = deserialize_message(data, JointState).header.stamp
    if stamp.sec * 1_000_000_000 + stamp.nanosec != stamp_of(data):
        raise RuntimeError('JointState stamp is not at the expected CDR offset')


def _percentiles(values: np.ndarray) -> tuple[float, float, float]:
    if values.size == 0:
        return (math.nan, math.nan, math.nan)
    p50, p99 = np.percentile(values, [50.0, 99.0])
    return float(p50), float(p99), float(values.max())


def summarise(rate: float, window_s: float, joint_states: list[tuple[int, bytes]],
              counts: list[int], cpu_s: float) -> dict[str, Any]:
    """Compute the figures of one node run from what the recorder got."""
    received = np.array([receipt for receipt, _ in joint_states], dtype=np.int64)
    stamps = np.array([stamp_of(data) for _, data in joint_states], dtype=np.int64)
    order = np.argsort(stamps, kind='stable')
    periods = np.diff(stamps[order]).astype(np.float64)
    deviation_ms = np.abs(periods - 1e9 / rate) * 1e-6
    latency_ms = (received - stamps).astype(np.float64) * 1e-6
    dev50, dev99, dev_max = _percentiles(deviation_ms)
    lat50, lat99, lat_max = _percentiles(latency_ms)
    topic_rates = {topic: count / window_s for topic, count in zip(STATE_TOPICS, counts)}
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
                 extra_args: Sequence[str] = ()) -> dict[str, Any]:
    """Start one node process, record it for ``duration`` s, stop it; its figures."""
    domain = random_domain_id(avoid_domains)
    args = list(command) + ['--ros-args', '--params-file', params_file,
                            '-p', f'publish_rate:={float(rate)!r}']
    if executor is not None:
        args += ['-p', f'executor:={executor}']
    args += list(extra_args)
    recorder = Recorder(domain)
    process = None
    result: dict[str, Any] = {'domain_id': domain, 'command': args}
    log = tempfile.TemporaryFile(mode='w+')  # a pipe could fill and block the node
    try:
        process = subprocess.Popen(args, env=ros_environment(domain),
                                   stdout=subprocess.DEVNULL, stderr=log, text=True)
        deadline = time.monotonic() + start_timeout
        while min(recorder.counts) == 0:
            if process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError('the node published nothing on '
                                   + ', '.join(t for t, c in zip(STATE_TOPICS, recorder.counts)
                                               if c == 0))
            time.sleep(0.02)
        _check_stamp_offset(recorder.joint_states[0][1])
        time.sleep(warmup)
        recorder.restart()
        cpu_start = process_cpu_seconds(process.pid)
        machine_start = machine_busy_seconds()
        own_start = time.process_time()
        start = time.monotonic()
        time.sleep(duration)
        cpu_end = process_cpu_seconds(process.pid)
        machine_end = machine_busy_seconds()
        own_end = time.process_time()
        window = time.monotonic() - start
        joint_states, counts = recorder.stop()
        if process.poll() is not None:
            raise RuntimeError(f'the node exited during the measurement ({process.returncode})')
        result.update(summarise(rate, window, joint_states, counts, cpu_end - cpu_start))
        result['subscriber_cpu_cores'] = (own_end - own_start) / window
        result['other_load_cores'] = max(0.0, (machine_end - machine_start) - (
            cpu_end - cpu_start) - (own_end - own_start)) / window
    except RuntimeError as error:
        result['error'] = str(error)
    finally:
        recorder.close()
        if process is not None:
            _stop(process)
        log.seek(0)
        result['stderr_tail'] = log.read()[-2000:]
        log.close()
    return result


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=10.0)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


# --- targets and the table ----------------------------------------------------------------
NODE_FIGURES = (
    # key, label, unit, format
    ('achieved_rate_hz', 'achieved rate (slowest of 7 topics)', 'Hz', '{:.1f}'),
    ('period_dev_p50_ms', 'period deviation p50', 'ms', '{:.4f}'),
    ('period_dev_p99_ms', 'period deviation p99', 'ms', '{:.4f}'),
    ('period_dev_max_ms', 'period deviation max', 'ms', '{:.3f}'),
    ('cpu_cores', 'CPU of the node process', 'cores', '{:.3f}'),
    ('latency_p50_ms', 'latency stamp->receipt p50', 'ms', '{:.3f}'),
    ('latency_p99_ms', 'latency stamp->receipt p99', 'ms', '{:.3f}'),
)
#: Context, not a property of the node: no ratio, no target.
CONTEXT_FIGURES = (
    ('other_load_cores', 'CPU of everything else on the machine', 'cores', '{:.2f}'),
)


def node_targets(rate: float) -> dict[str, tuple[str, Callable[[dict, dict], float], float]]:
    """Map figure key -> (text, value from (run, baseline), limit); <= unless >=."""
    if rate == 1000.0:
        return {
            'achieved_rate_hz': ('>= 99.5 %', lambda r, b: r['achieved_rate_fraction'], 0.995),
            'period_dev_p99_ms': ('<= 0.25 ms', lambda r, b: r['period_dev_p99_ms'], 0.25),
            'cpu_cores': ('<= 0.35 x baseline',
                          lambda r, b: r['cpu_cores'] / b['cpu_cores'], 0.35),
            'latency_p99_ms': ('<= 1 ms', lambda r, b: r['latency_p99_ms'], 1.0),
        }
    if rate == 5000.0:
        return {'achieved_rate_hz': ('>= 98 %', lambda r, b: r['achieved_rate_fraction'],
                                     0.98)}
    return {}


def _passes(text: str, value: float, limit: float) -> bool:
    return value >= limit if text.startswith('>=') else value <= limit


def _ratio(value: float, base: float) -> float:
    return value / base if base else math.nan


def evaluate(report: dict[str, Any]) -> list[dict[str, Any]]:
    """List the table rows (also the JSON ``rows``): every figure, ratio, target, result."""
    rows = []
    kin = report['kinematics']
    for label, key, unit, fmt, target, limit in (
            ('solve_state (closed form, scalar)', 'scalar_us', 'us/state', '{:.3f}',
             '<= 3 us', 3.0),
            ('solve_states (NumPy, 10^6 samples)', 'vectorised_states_per_s', 'states/s',
             '{:.3g}', '>= 2e7 states/s', 2e7),
            ('MultibodySolver.solve (numerical, warm)', 'numerical_us', 'us/state', '{:.1f}',
             None, None),
            ('numerical / closed form', 'numerical_over_scalar', 'x', '{:.1f}',
             '>= 20 x', 20.0)):
        value = kin[key]
        rows.append({'section': 'kinematics', 'subject': 'iscm_ros.kinematics.closed_form'
                     if key != 'numerical_us' else 'iscm_ros.kinematics.multibody',
                     'figure': label, 'key': key, 'value': value, 'unit': unit,
                     'text': fmt.format(value), 'ratio': None, 'target': target,
                     'pass': None if target is None else _passes(target, value, limit)})
    for run in report['nodes']:
        base = next((b for b in report['nodes'] if b['node'] == 'baseline'
                     and b['rate'] == run['rate']), None)
        targets = node_targets(run['rate']) if run['node'] != 'baseline' else {}
        subject = run['node'] + (f' ({run["executor"]})' if run.get('executor') else '')
        section = f'node @ {run["rate"]:g} Hz'
        for key, label, unit, fmt in NODE_FIGURES + CONTEXT_FIGURES:
            value = run.get(key, math.nan)
            text = fmt.format(value)
            if key == 'achieved_rate_hz':
                text += f' ({100.0 * run.get("achieved_rate_fraction", math.nan):.2f} %)'
            ratio = None
            if run['node'] != 'baseline' and base is not None and (key, label, unit,
                                                                   fmt) in NODE_FIGURES:
                ratio = _ratio(value, base.get(key, math.nan))
            target, passed = None, None
            if key in targets:
                target, measure, limit = targets[key]
                if 'error' in run or base is None or 'error' in base:
                    passed = False
                else:
                    passed = _passes(target, measure(run, base), limit)
            rows.append({'section': section, 'subject': subject, 'figure': label,
                         'key': key, 'value': value, 'unit': unit, 'text': text,
                         'ratio': ratio, 'target': target, 'pass': passed})
    return rows


def format_table(report: dict[str, Any]) -> str:
    """Render the one table as plain text."""
    machine = report['machine']
    header = ('section', 'subject', 'figure', 'value', 'unit', '/ baseline', 'target',
              'result')
    lines = [[row['section'], row['subject'], row['figure'], row['text'], row['unit'],
              '-' if row['ratio'] is None else f'{row["ratio"]:.2f}x',
              row['target'] or '-',
              '-' if row['pass'] is None else ('PASS' if row['pass'] else 'FAIL')]
             for row in report['rows']]
    widths = [max(len(str(cells[i])) for cells in [header] + lines) for i in range(len(header))]

    def render(cells: Sequence[str]) -> str:
        return '  '.join(str(c).ljust(w) for c, w in zip(cells, widths)).rstrip()

    out = [f'iscm-bench: {machine["nproc"]} CPU(s), {machine["cpu_model"]}, '
           f'Python {machine["python"]}, {machine["rmw"]}; '
           f'{report["settings"]["duration"]:g} s per node run after '
           f'{report["settings"]["warmup"]:g} s warm-up',
           render(header), render(['-' * w for w in widths])]
    out += [render(cells) for cells in lines]
    for run in report['nodes']:
        if 'error' in run:
            out.append(f'ERROR {run["node"]} @ {run["rate"]:g} Hz: {run["error"]}; '
                       f'stderr: {run.get("stderr_tail", "").strip()[-300:]}')
    passed = [row['pass'] for row in report['rows'] if row['pass'] is not None]
    out.append(f'targets: {sum(passed)}/{len(passed)} PASS')
    return '\n'.join(out)


# --- command line -------------------------------------------------------------------------
def _rates(text: str) -> list[float]:
    try:
        rates = [float(part) for part in text.split(',') if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected e.g. 1000,5000') from None
    if not rates or any(not 0.0 < rate <= MAX_PUBLISH_RATE for rate in rates):
        raise argparse.ArgumentTypeError(
            f'{text!r}: rates must be in (0, {MAX_PUBLISH_RATE:g}] Hz')
    return rates


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f'{text!r}: must be > 0')
    return value


def build_parser() -> argparse.ArgumentParser:
    """Build the iscm-bench argument parser."""
    parser = argparse.ArgumentParser(
        prog='iscm-bench', description=__doc__.split('\n\n', 1)[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=_positive, default=8.0,
                        help='seconds measured per node run, warm-up excluded (default 8)')
    parser.add_argument('--warmup', type=float, default=1.0,
                        help='seconds between the first message and the window (default 1)')
    parser.add_argument('--rates', type=_rates, default=[1000.0, 5000.0],
                        help='comma-separated publish rates [Hz] (default 1000,5000)')
    parser.add_argument('--executor', choices=EXECUTORS + ('both',), default='both',
                        help='executor(s) of iscm_node, one row each (default both)')
    parser.add_argument('--params-file', default=None,
                        help='parameter file given to both nodes (default config/iscm.yaml)')
    parser.add_argument('--json', action='store_true', help='print JSON instead of the table')
    parser.add_argument('--strict', action='store_true',
                        help='exit with status 2 when a target fails')
    return parser


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Measure everything; return the report (settings, machine, kinematics, nodes, rows)."""
    params_file = args.params_file or default_params_file()
    executors = list(EXECUTORS) if args.executor == 'both' else [args.executor]
    report: dict[str, Any] = {
        'settings': {'duration': args.duration, 'warmup': args.warmup, 'rates': args.rates,
                     'executors': executors, 'params_file': params_file,
                     'node_command': node_command(), 'baseline_command': baseline_command()},
        'machine': machine_info(),
        'kinematics': bench_kinematics(),
        'nodes': [],
    }
    used: list[int] = []
    for rate in args.rates:
        runs = [('baseline', baseline_command(), None)]
        runs += [('iscm_node', node_command(), executor) for executor in executors]
        for name, command, executor in runs:
            result = measure_node(command, params_file, rate, args.duration, args.warmup,
                                  executor=executor, avoid_domains=used)
            used.append(result['domain_id'])
            result.update({'node': name, 'rate': rate, 'executor': executor})
            report['nodes'].append(result)
    report['rows'] = evaluate(report)
    return report


def main(argv: Optional[list[str]] = None) -> int:
    """Entry point of ``iscm-bench``."""
    args = build_parser().parse_args(argv)
    report = run(args)
    if args.json:
        print(json.dumps(report, indent=2, allow_nan=True))
    else:
        print(format_table(report))
    if any('error' in node for node in report['nodes']):
        return 1
    if args.strict and any(row['pass'] is False for row in report['rows']):
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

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
The ride section: macpherson_node's road mode against its shaker mode, in the same run.

At the first of ``--rates`` (issue 21's targets at 1 kHz, ``ride.step`` 1 ms), each in
its own process and domain
(:func:`.node_run.measure_node`), alternating ``rounds`` times:

* ``clock``: the shaker on ``config/quarter_car.yaml`` (joint_states and the ten corner
  topics);
* ``road``: ``drive.mode:=road`` on ``config/quarter_car_iso.yaml`` (an ISO 8608 class C
  road at 20 m/s), joint_states and sixteen Float64 topics, with a 1 kHz
  ``strut_force_command`` (a 200 N sine at 1 Hz, from a thread of its own context) whose
  receipt -> applied latency the node measures itself (steady clock, receipt in the
  subscription callback to the first step that applies it) and reports in /diagnostics
  (``command latency p99 [ms]``, over its last 2000 commands), read here at the end of
  the window.

Rows: achieved rate (slowest topic), CPU of each mode (the median over the rounds),
road / clock CPU, the command latency p99; targets of issue 21: rate >= 99.5 %, CPU ratio
<= 1.25, latency p99 <= 2 ms.  And, in process, what each mode computes per 1 kHz tick
before publishing (:func:`bench_ticks`): the shaker's solve and sample, the plant's step
(RK4 on the ISO road, the command rule) and sample, best of 5 rounds of 2000 ticks.
"""

from __future__ import annotations

import math
import statistics
import threading
import time
from typing import Any

from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_RIDE_TOPICS,
                                STRUT_FORCE_COMMAND_TOPIC)
from iscm_ros.tools.bench.files import default_params_file, macpherson_command
from iscm_ros.tools.bench.node_run import measure_node
from iscm_ros.tools.bench.pacing import paced
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import make_row, passes, Row

RATE = 1000.0
ROUNDS = 2
LATENCY_KEY = 'command latency p99 [ms]'
TARGETS = {'rate': ('>= 99.5 %', 0.995), 'cpu_ratio': ('<= 1.25', 1.25),
           'latency': ('<= 2 ms', 2.0)}


class CommandFeed:
    """A strut_force_command at ``rate`` and the node's latency p99, in a context of its own."""

    def __init__(self, node: Any, rate: float = RATE) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Float64
        from diagnostic_msgs.msg import DiagnosticArray

        self.sent: list[int] = []  # measure_process counts it; no stamps to match
        self.latency_ms = math.nan
        self._context = Context()
        rclpy.init(context=self._context, domain_id=node.context.get_domain_id(),
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self._node = rclpy.create_node('iscm_bench_command', context=self._context)
        self._publish = self._node.create_publisher(
            Float64, STRUT_FORCE_COMMAND_TOPIC,
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)).publish
        self._node.create_subscription(DiagnosticArray, '/diagnostics', self._status, 10)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._message = Float64()
        self._period = 1.0 / rate
        self._running = True
        self._threads = [threading.Thread(target=self._run, daemon=True),
                         threading.Thread(target=self._spin, daemon=True)]
        for thread in self._threads:
            thread.start()

    def _status(self, array: Any) -> None:
        for status in array.status:
            for value in status.values:
                if value.key == LATENCY_KEY and value.value != 'n/a':
                    self.latency_ms = float(value.value)

    def _spin(self) -> None:
        while self._running and self._context.ok():
            self._executor.spin_once(timeout_sec=0.05)

    def _run(self) -> None:
        start = time.monotonic()
        for _ in paced(self._period, lambda: self._running):
            self._message.data = 200.0 * math.sin(2.0 * math.pi * (time.monotonic() - start))
            self._publish(self._message)
            self.sent.append(0)

    def close(self) -> None:
        """Wait for a latency in the diagnostics (1 Hz; at most 3 s), stop, shut down."""
        import rclpy
        deadline = time.monotonic() + 3.0
        while math.isnan(self.latency_ms) and time.monotonic() < deadline:
            time.sleep(0.05)
        self._running = False
        for thread in self._threads:
            thread.join(timeout=5.0)
        self._executor.shutdown()
        self._node.destroy_node()
        rclpy.try_shutdown(context=self._context)


def bench_ticks() -> dict[str, float]:
    """Time the compute of one tick of each mode [us], without publishing."""
    import timeit
    from iscm_ros.drives.strut_force import StrutForceCommand
    from iscm_ros.node.macpherson_node import corner_sample
    from iscm_ros.node.ride_plant import road_sample
    from iscm_ros.parameters import load_parameter_file
    from iscm_ros.parameters.macpherson_node import build_config
    from iscm_ros.ride import QuarterCar
    from iscm_ros.ride.plant import RidePlant

    values = load_parameter_file(default_params_file('quarter_car_iso.yaml'),
                                 node_name='macpherson_node')
    values['drive.mode'] = 'road'
    config = build_config(values)
    corner, road = config.corner, config.road
    camber = corner.state(0.0).camber_angle
    ticks = 2000

    def clock_ticks() -> None:
        for k in range(ticks):
            travel = 0.02 * math.sin(2.0 * math.pi * k / RATE)
            corner_sample(corner, camber, corner.state_at_wheel_travel(travel), 0.1)

    def road_ticks() -> None:
        plant = RidePlant(QuarterCar(corner, road.ride.quarter_car), road.road, road.step)
        command = StrutForceCommand(road.command_timeout, road.max_force, road.semi_active)
        command.offer(100.0, 0)
        for k in range(1, ticks + 1):
            plant.advance_to(k / RATE, lambda state: command.force(
                0, plant.strut_velocity(state)))
            road_sample(corner, camber, plant.output())

    return {key: min(timeit.repeat(run, number=1, repeat=5)) / ticks * 1e6
            for key, run in (('clock_tick_us', clock_ticks), ('road_tick_us', road_ticks))}


def measure_ride(settings: dict[str, Any]) -> dict[str, Any]:
    """Run the shaker and the road mode alternately, ``ROUNDS`` times each."""
    rate = settings['rates'][0]
    runs: list[dict[str, Any]] = []
    used: list[int] = []
    clock_params = default_params_file('quarter_car.yaml')
    road_params = default_params_file('quarter_car_iso.yaml')
    for _ in range(settings.get('ride_rounds', ROUNDS)):
        for mode in ('clock', 'road'):
            feeds: dict[str, CommandFeed] = {}

            def feed(node: Any) -> CommandFeed:
                feeds['feed'] = CommandFeed(node)
                return feeds['feed']

            road = mode == 'road'
            result = measure_node(
                macpherson_command(), road_params if road else clock_params, rate,
                settings['duration'], settings['warmup'], avoid_domains=used,
                extra_args=['-p', 'drive.mode:=road', '-p', 'marker_rate:=10.0', '-p',
                            f'ride.step:={min(0.001, 1.0 / rate)!r}'] if road
                else ['-p', 'marker_rate:=10.0'],
                float_topics=MACPHERSON_FLOAT_TOPICS + (MACPHERSON_RIDE_TOPICS if road else ()),
                feed=feed if road else None)
            used.append(result['domain_id'])
            if road:
                result['command_latency_p99_ms'] = feeds['feed'].latency_ms
            result.update({'node': 'macpherson_node', 'mode': mode, 'rate': rate})
            runs.append(result)
    return {'rate': rate, 'runs': runs, 'ticks': bench_ticks()}


def _median(runs: list[dict[str, Any]], mode: str, key: str) -> float:
    values = [run.get(key, math.nan) for run in runs if run['mode'] == mode
              and 'error' not in run]
    return statistics.median(values) if values else math.nan


def ride_rows(data: dict[str, Any]) -> list[Row]:
    """Rows of the section: per mode rate and CPU, the CPU ratio, the command latency."""
    runs, rate = data['runs'], data['rate']
    section = f'ride @ {rate:g} Hz'
    targeted = rate == RATE  # issue 21's targets are at 1 kHz
    rows = []
    for mode in ('clock', 'road'):
        subject = f'macpherson_node ({mode})'
        fraction = min((run.get('achieved_rate_fraction', math.nan) for run in runs
                        if run['mode'] == mode), default=math.nan)
        target, limit = TARGETS['rate']
        rows.append(make_row(section, subject, 'achieved rate (slowest topic, worst round)',
                             'achieved_rate_fraction', fraction, '%',
                             f'{100.0 * fraction:.2f} %', target=target if mode == 'road'
                             and targeted else None, passed=passes(target, fraction, limit)
                             if mode == 'road' and targeted else None))
        cpu = _median(runs, mode, 'cpu_cores')
        rows.append(make_row(section, subject, 'CPU (median of rounds)', 'cpu_cores', cpu,
                             'cores', f'{cpu:.3f}'))
    ratio = _median(runs, 'road', 'cpu_cores') / _median(runs, 'clock', 'cpu_cores')
    target, limit = TARGETS['cpu_ratio']
    rows.append(make_row(section, 'macpherson_node (road)', 'CPU road / clock', 'cpu_ratio',
                         ratio, '-', f'{ratio:.3f}', target=target if targeted else None,
                         passed=passes(target, ratio, limit) if targeted else None))
    ticks = data.get('ticks', {})
    for key, subject, what in (
            ('clock_tick_us', 'macpherson_node (clock)', 'solve + sample'),
            ('road_tick_us', 'macpherson_node (road)', 'plant step + sample')):
        value = ticks.get(key, math.nan)
        rows.append(make_row(section, subject, f'compute per tick, in process ({what})', key,
                             value, 'us', f'{value:.1f}'))
    latency = max((run.get('command_latency_p99_ms', math.nan) for run in runs
                   if run['mode'] == 'road'), default=math.nan)
    target, limit = TARGETS['latency']
    rows.append(make_row(section, 'macpherson_node (road)',
                         'strut_force_command receipt -> applied p99 (worst round)',
                         'command_latency_p99_ms', latency, 'ms', f'{latency:.3f}',
                         target=target if targeted else None,
                         passed=passes(target, latency, limit) if targeted else None))
    return rows


def ride_errors(data: dict[str, Any]) -> list[str]:
    """One line per run of the section that could not be measured."""
    return [f'ERROR macpherson_node ({run["mode"]}) @ {run["rate"]:g} Hz: {run["error"]}; stderr: '
            f'{run.get("stderr_tail", "").strip()[-300:]}' for run in data['runs']
            if 'error' in run]


SECTION = Section('ride', measure_ride, ride_rows, ride_errors, order=60)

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
Soak tests: iscm_node's Python heap stays flat at 1 kHz, and the soak would see a leak.

The node runs in its own process, traced by tracemalloc (:mod:`iscm_ros.tools.soak`), with
a subscriber on all seven topics in this process.  The heap slope is a Theil-Sen estimate
over the samples after the warm-up, so a garbage collection or an allocator step does not
tilt it.  The same measurement, on a node patched (in its own process) to keep one float
per tick, must see that leak: the flat result is not a test that cannot fail.
"""

import json
import math
import os
import subprocess
import sys

from iscm_ros.node.diagnostics import DEFAULT_CAPACITY
from iscm_ros.tools.soak import run_soak, theil_sen_slope, traced_node_command
import pytest

pytestmark = pytest.mark.ros

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RATE_HZ = 1000.0
#: The heap settles within the first minute (growth ~1 kB/s at 30 s, ~300 B/s at 60 s, then
#: rclpy's 120 B/s); the diagnostics' ring of tick times grows one int a tick until full.
WARMUP_S = 40.0
WARMUP_MESSAGES = DEFAULT_CAPACITY + 1000
SOAK_S = 30.0
SAMPLE_PERIOD_S = 0.5
#: Heap slope [B/s] a flat node stays under: one byte per tick, far below one object per
#: tick (>= 16 kB/s) and far above the noise of a 30 s window (+-50 B/s, measured).  A
#: smaller, per-second leak (rclpy's 24 B per spin slice: 120 B/s) needs the long soak.
FLAT_BYTES_PER_S = 1000.0
#: One float kept per tick: 24 B object + 8 B list slot.
LEAK_BYTES_PER_TICK = 32.0
LEAKY_NODE_CODE = '\n'.join((
    'from iscm_ros.node import iscm_node',
    'kept = []',
    'tick = iscm_node.IscmNode._tick',
    'def leaky_tick(self):',
    '    kept.append(float(len(kept)))',
    '    tick(self)',
    'iscm_node.IscmNode._tick = leaky_tick',
    'from iscm_ros.tools.soak import node_with_heap_reports',
    'raise SystemExit(node_with_heap_reports())',
))


def test_theil_sen_ignores_a_step():
    times = [float(t) for t in range(100)]
    values = [3.0 * t + (500.0 if t == 50 else 0.0) for t in times]
    assert theil_sen_slope(times, values) == pytest.approx(3.0)
    assert math.isnan(theil_sen_slope([0.0], [1.0]))


@pytest.mark.slow
def test_the_heap_stays_flat_at_1khz():
    result = run_soak(SOAK_S, RATE_HZ, WARMUP_S, SAMPLE_PERIOD_S,
                      warmup_messages=WARMUP_MESSAGES)
    assert result.error is None, result.error + result.stderr_tail
    assert len(result.samples) >= SOAK_S / SAMPLE_PERIOD_S
    assert all(sample.heap_bytes for sample in result.samples)
    assert result.messages >= 0.5 * RATE_HZ * SOAK_S, result.to_dict()
    slope = result.heap_slope_bytes_per_s
    assert abs(slope) < FLAT_BYTES_PER_S, (
        f'heap slope {slope:+.1f} B/s after {WARMUP_S:g} s warm-up; samples '
        f'{[sample.heap_bytes for sample in result.rows(10)]}')


@pytest.mark.slow
def test_the_soak_sees_a_per_tick_leak():
    command = traced_node_command()[:-1] + [LEAKY_NODE_CODE]
    result = run_soak(SOAK_S / 3.0, RATE_HZ, WARMUP_S, SAMPLE_PERIOD_S, command=command,
                      warmup_messages=WARMUP_MESSAGES)
    assert result.error is None, result.error + result.stderr_tail
    ticks_per_s = result.messages / result.samples[-1].elapsed_s
    expected = LEAK_BYTES_PER_TICK * ticks_per_s
    slope = result.heap_slope_bytes_per_s
    assert slope > 10.0 * FLAT_BYTES_PER_S
    assert 0.5 * expected < slope < 2.0 * expected, (slope, expected)


@pytest.mark.slow
def test_the_command_line_runs_the_installed_node_and_reports_rss():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([REPO] + [p for p in env.get('PYTHONPATH', '')
                                                  .split(os.pathsep) if p])
    completed = subprocess.run(
        [sys.executable, '-m', 'iscm_ros.tools.soak', '--soak', '3', '--warmup', '1',
         '--rate', '200', '--rss-only', '--json'],
        cwd=REPO, env=env, capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stdout[-2000:] + completed.stderr[-2000:]
    report = json.loads(completed.stdout)
    assert report['error'] is None
    assert report['samples'] and all(s['rss_kib'] > 0 and s['heap_bytes'] is None
                                     for s in report['samples'])
    assert report['messages'] > 0 and math.isfinite(report['rss_slope_kib_per_h'])
    assert set(report['topic_messages'].values()) and min(report['topic_messages'].values())

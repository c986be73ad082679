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

The node runs in its own process, traced by tracemalloc (:mod:`iscm_ros.tools.bench.soak`),
with a subscriber on all seven topics in this process.  The heap slope is a Theil-Sen estimate
over the samples after the warm-up, so a garbage collection or an allocator step does not
tilt it.  The same measurement, on a node patched (in its own process) to keep one float
per tick, must see that leak: the flat result is not a test that cannot fail.

The other targets, short: macpherson_node's shaker loop is soaked on all eleven of its
topics, and iscm_node in ``drive.mode:=joint_state`` under a JointState flood on
``drive_joint_states``, every input sample either answered or counted as unpublished.
"""

import json
import math
import os
import re
import subprocess
import sys

from iscm_ros.interface import (FLOAT_TOPICS, JOINT_STATES_TOPIC, MACPHERSON_FLOAT_TOPICS,
                                MACPHERSON_NODE_NAME, NODE_NAME)
from iscm_ros.node.diagnostics import DEFAULT_CAPACITY
from iscm_ros.tools.bench import cli, soak
from iscm_ros.tools.bench.soak import (FLOOD_RATE_HZ, flood_recording, format_report,
                                       run_soak, TARGETS, theil_sen_slope, traced_node_command)
import numpy as np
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
    'from iscm_ros.tools.bench.soak import node_with_heap_reports',
    'raise SystemExit(node_with_heap_reports())',
))


def test_theil_sen_ignores_a_step():
    times = [float(t) for t in range(100)]
    values = [3.0 * t + (500.0 if t == 50 else 0.0) for t in times]
    assert theil_sen_slope(times, values) == pytest.approx(3.0)
    assert math.isnan(theil_sen_slope([0.0], [1.0]))


@pytest.mark.long
@pytest.mark.slow
@pytest.mark.parametrize('target, rate', [('iscm_node', RATE_HZ), ('macpherson_node', RATE_HZ),
                                          ('iscm_node_flood', FLOOD_RATE_HZ)],
                         ids=['iscm_node', 'macpherson_node', 'joint_state_flood'])
def test_the_heap_stays_flat(target, rate):
    """The timer loops at 1 kHz, and the joint_state drive under a 10 kHz input flood."""
    result = run_soak(SOAK_S, rate, WARMUP_S, SAMPLE_PERIOD_S,
                      warmup_messages=WARMUP_MESSAGES, target=TARGETS[target])
    assert result.error is None, result.error + result.stderr_tail
    assert len(result.samples) >= SOAK_S / SAMPLE_PERIOD_S
    assert all(sample.heap_bytes for sample in result.samples)
    # A flood's outputs are the inputs the node took: fewer than offered, but flowing.
    assert result.messages >= 0.5 * min(rate, RATE_HZ) * SOAK_S, result.to_dict()
    slope = result.heap_slope_bytes_per_s
    assert abs(slope) < FLAT_BYTES_PER_S, (
        f'heap slope {slope:+.1f} B/s after {WARMUP_S:g} s warm-up; samples '
        f'{[sample.heap_bytes for sample in result.rows(10)]}')


@pytest.mark.long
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
        [sys.executable, '-m', 'iscm_ros.tools.bench.soak', '--soak', '3', '--warmup', '1',
         '--rate', '200', '--rss-only', '--json'],
        cwd=REPO, env=env, capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stdout[-2000:] + completed.stderr[-2000:]
    report = json.loads(completed.stdout)
    assert report['error'] is None
    assert report['samples'] and all(s['rss_kib'] > 0 and s['heap_bytes'] is None
                                     for s in report['samples'])
    assert report['messages'] > 0 and math.isfinite(report['rss_slope_kib_per_h'])
    assert set(report['topic_messages'].values()) and min(report['topic_messages'].values())


def test_the_flood_turns_the_crank_once_a_second_and_loops_without_a_seam():
    recording = flood_recording(FLOOD_RATE_HZ)
    assert recording.times.size == FLOOD_RATE_HZ and recording.period == pytest.approx(1.0)
    np.testing.assert_allclose(np.diff(recording.times), 1.0 / FLOOD_RATE_HZ, rtol=1e-9)
    # From the last row to the next pass's first (0 = 2 pi) is one more step.
    steps = np.diff(np.append(recording.positions, 2.0 * math.pi))
    np.testing.assert_allclose(steps, 2.0 * math.pi / FLOOD_RATE_HZ, rtol=1e-9)


def test_each_target_takes_its_topics_from_the_interface():
    assert TARGETS['iscm_node'].topics == (JOINT_STATES_TOPIC,) + FLOAT_TOPICS
    assert TARGETS['macpherson_node'].topics == (JOINT_STATES_TOPIC,) + MACPHERSON_FLOAT_TOPICS
    assert TARGETS['iscm_node_flood'].topics == TARGETS['iscm_node'].topics
    assert TARGETS['iscm_node'].node_module.endswith(NODE_NAME)
    assert TARGETS['macpherson_node'].node_module.endswith(MACPHERSON_NODE_NAME)


@pytest.mark.parametrize('argv, reason', [
    (['--soak-drive-flood', '--rate', '500'], '--rate is the clock loop'),
    (['--soak-drive-flood', '--soak-node', 'macpherson_node'],
     '--soak-drive-flood drives iscm_node, not macpherson_node'),
    (['--top', '--rss-only'], '--top needs the traced node'),
])
def test_contradicting_options_exit_2_with_one_line(argv, reason, capsys):
    assert cli.main(['--soak', '1'] + argv) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and reason in err


def test_every_soak_option_reaches_the_soak_parser(capsys):
    # Without --soak SECONDS the soak's parser (not the bench's) says what is missing.
    with pytest.raises(SystemExit) as status:
        cli.main(['--soak-node', 'macpherson_node'])
    assert status.value.code == 2
    assert 'iscm-bench --soak' in capsys.readouterr().err
    assert soak.build_parser().parse_args(['--soak', '1', '--soak-drive-flood']) \
        .soak_drive_flood == FLOOD_RATE_HZ


@pytest.mark.slow
def test_a_macpherson_soak_samples_its_heap_and_all_eleven_topics():
    rate, seconds = 500.0, 6.0
    result = run_soak(seconds, rate, 3.0, SAMPLE_PERIOD_S, target=TARGETS['macpherson_node'])
    assert result.error is None, result.error + result.stderr_tail
    assert 'iscm_ros.node.macpherson_node' in ' '.join(result.command)
    assert f'publish_rate:={rate!r}' in result.command
    assert tuple(result.topic_messages) == (JOINT_STATES_TOPIC,) + MACPHERSON_FLOAT_TOPICS
    # Every topic counted (how many a traced node on a loaded host publishes is no bound).
    assert min(result.topic_messages.values()) > 0, result.topic_messages
    assert len(result.samples) >= seconds / SAMPLE_PERIOD_S
    assert all(sample.heap_bytes and sample.rss_kib for sample in result.samples)
    assert math.isfinite(result.heap_slope_bytes_per_s)
    assert 'iscm soak: macpherson_node' in format_report(result)


@pytest.mark.slow
def test_a_flood_soak_drives_iscm_node_through_drive_joint_states():
    seconds = 6.0
    result = run_soak(seconds, FLOOD_RATE_HZ, 3.0, SAMPLE_PERIOD_S,
                      target=TARGETS['iscm_node_flood'])
    assert result.error is None, result.error + result.stderr_tail
    assert 'drive.mode:=joint_state' in result.command
    assert not any(arg.startswith('publish_rate') for arg in result.command)
    assert result.flood_rate_hz == FLOOD_RATE_HZ
    assert min(result.topic_messages.values()) > 0, result.topic_messages
    assert all(sample.heap_bytes for sample in result.samples)
    # Outputs carry their input's stamp, and the flood stamps its schedule: published +
    # unpublished spans the window, give or take how late the flood ran (a busy machine)
    # and the samples in flight (0.5 s: far more than the node's latency).
    late_s = float(re.search(r'latest row ([0-9.]+) ms late', result.flood_summary)[1]) / 1e3
    offered = result.messages + result.missed_ticks
    elapsed = result.samples[-1].elapsed_s
    assert abs(offered - FLOOD_RATE_HZ * elapsed) <= FLOOD_RATE_HZ * (late_s + 0.5), (
        offered, elapsed, result.flood_summary)
    report = format_report(result)
    assert 'JointState flood' in report and 'unpublished inputs' in report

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
The typed-subscriber section: the nodes under the load most users put on them.

The same runs as the node sections (:func:`.node_run.measure_node`), at the first rate
of the run (1 kHz by default), but the bench subscribes to every state topic with plain
typed rclpy subscriptions (each message deserialised into a Python object) instead of
raw ones: the baseline, iscm_node per executor, the corner baseline and
macpherson_node (events; read against the corner baseline, as in its own section), the C
reference publisher of :mod:`.floor` twice -- iscm_node's seven typed messages, then
macpherson_node's eleven, through rcl with no Python: the middleware's floor -- and
:mod:`.python_floor`, the same seven messages through rclpy with nothing else: rclpy's
floor.  Every node's CPU is also given as a ratio to the floors of its own messages
(``CPU / floor``; the baseline publishes iscm_node's); without a C compiler the C floor
rows are left out with a note saying why.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from typing import Any

from iscm_ros.interface import (DEFAULT_JOINT_NAMES, FLOAT_TOPICS, JOINT_STATES_TOPIC,
                                MACPHERSON_FLOAT_TOPICS, MACPHERSON_JOINT_NAMES,
                                STATE_QOS_DEPTH)
from iscm_ros.tools.bench.files import (default_params_file, macpherson_command,
                                        python_floor_command)
from iscm_ros.tools.bench.floor import build_floor, floor_command
from iscm_ros.tools.bench.node_run import measure_node, measure_process, Runs
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.sections.suspension import BASELINE_MODE, BASELINE_SUBJECT
from iscm_ros.tools.bench.targets import make_row, node_errors, node_rows, passes, Row

#: The floor runs: iscm_node's seven messages and macpherson_node's eleven in C, the seven
#: in Python.
FLOOR_NODES = ('floor', 'floor_corner', 'floor_python')
#: Their subjects in the table.
FLOOR_SUBJECTS = {'floor': 'floor (C, rcl, 7 topics)', 'floor_corner': 'floor (C, rcl, 11 topics)',
                  'floor_python': 'floor (Python, rclpy, 7 topics)'}
#: Which floors each node is read against (its own messages); the target is on the first.
FLOOR_OF = {'baseline': ('floor', 'floor_python'), 'iscm_node': ('floor', 'floor_python'),
            'baseline_corner': ('floor_corner',), 'macpherson_node': ('floor_corner',),
            'floor_python': ('floor',)}
#: The eleven-topic runs, read against the corner baseline (baseline --corner).
CORNER_BASELINE = 'baseline_corner'
CORNER_RUNS = (CORNER_BASELINE, 'macpherson_node', 'floor_corner')
SUBJECTS = {**FLOOR_SUBJECTS, CORNER_BASELINE: BASELINE_SUBJECT}
#: iscm_node's CPU against the floor, at 1 kHz (issue 11).
FLOOR_TARGET = ('<= 1.3 x floor', 1.3)


def measure_typed(settings: dict[str, Any]) -> dict[str, Any]:
    """Run baseline, iscm_node, macpherson_node and the floor under typed subscribers."""
    rate = settings['rates'][0]
    duration, warmup = settings['duration'], settings['warmup']
    runs = Runs()
    runs.keep(measure_node(settings['baseline_command'], settings['params_file'], rate,
                           duration, warmup, avoid_domains=runs.used, typed=True),
              'baseline', rate)
    for executor in settings['executors']:
        runs.keep(measure_node(settings['node_command'], settings['params_file'], rate,
                               duration, warmup, executor=executor, avoid_domains=runs.used,
                               typed=True), 'iscm_node', rate, executor)
    corner = default_params_file('macpherson.yaml')
    runs.keep(measure_node(settings['baseline_command'] + [BASELINE_MODE], corner, rate,
                           duration, warmup, avoid_domains=runs.used,
                           float_topics=MACPHERSON_FLOAT_TOPICS, typed=True),
              CORNER_BASELINE, rate)
    runs.keep(measure_node(macpherson_command(), corner, rate, duration, warmup,
                           executor='events', avoid_domains=runs.used,
                           float_topics=MACPHERSON_FLOAT_TOPICS, typed=True),
              'macpherson_node', rate, 'events')
    notes = measure_c_floors(runs, rate, duration, warmup)
    runs.keep(measure_process(python_floor_command(rate), rate, duration, warmup,
                              avoid_domains=runs.used, typed=True), FLOOR_NODES[2], rate)
    return {'rate': rate, 'nodes': runs.nodes, 'notes': notes}


def measure_c_floors(runs: Runs, rate: float, duration: float, warmup: float) -> list[str]:
    """Build floor.c and run it with each node's messages; the note when it cannot build."""
    directory = tempfile.mkdtemp(prefix='iscm-bench-floor-')
    try:
        build = build_floor(directory)
        if build.executable is None:
            return [f'NOTE floor (C, rcl) @ {rate:g} Hz skipped: {build.reason}']
        for name, joints, topics in ((FLOOR_NODES[0], DEFAULT_JOINT_NAMES, FLOAT_TOPICS),
                                     (FLOOR_NODES[1], MACPHERSON_JOINT_NAMES,
                                      MACPHERSON_FLOAT_TOPICS)):
            command = floor_command(build.executable, rate, STATE_QOS_DEPTH,
                                    JOINT_STATES_TOPIC, joints, topics)
            runs.keep(measure_process(command, rate, duration, warmup,
                                      avoid_domains=runs.used, float_topics=topics,
                                      typed=True), name, rate)
        return []
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def typed_rows(data: dict[str, Any]) -> list[Row]:
    """Return the node rows (ratios to the baseline) and each CPU against its floor."""
    rows = []
    # Two groups, each read against its own baseline: iscm_node's and the corner's.
    corner = [dict(run, node='baseline') if run['node'] == CORNER_BASELINE else run
              for run in data['nodes'] if run['node'] in CORNER_RUNS]
    iscm = [run for run in data['nodes'] if run['node'] not in CORNER_RUNS]
    for group, baseline_subject in ((iscm, 'baseline'), (corner, BASELINE_SUBJECT)):
        for row in node_rows(group):
            row['section'] = 'typed sub ' + row['section']
            row['subject'] = baseline_subject if row['subject'] == 'baseline' else \
                SUBJECTS.get(row['subject'], row['subject'])
            rows.append(row)
    floors = {run['node']: run for run in data['nodes']
              if run['node'] in FLOOR_NODES and 'error' not in run}
    for run in data['nodes']:
        for order, name in enumerate(FLOOR_OF.get(run['node'], ())):
            floor = floors.get(name)
            if floor is None:
                continue
            subject = SUBJECTS.get(run['node'], run['node']) + (
                f' ({run["executor"]})' if run.get('executor') else '')
            value = run.get('cpu_cores', math.nan) / floor['cpu_cores'] \
                if floor['cpu_cores'] else math.nan
            target, passed = None, None
            if run['node'] == 'iscm_node' and run['rate'] == 1000.0 and order == 0:
                target = FLOOR_TARGET[0]
                passed = 'error' not in run and passes(target, value, FLOOR_TARGET[1])
            rows.append(make_row(f'typed sub node @ {run["rate"]:g} Hz', subject,
                                 f'CPU / {FLOOR_SUBJECTS[name]}', 'cpu_over_floor', value,
                                 'x', f'{value:.2f}', target=target, passed=passed))
    return rows


def typed_errors(data: dict[str, Any]) -> list[str]:
    """One line per run of the section that could not be measured."""
    return node_errors(data['nodes'])


def typed_notes(data: dict[str, Any]) -> list[str]:
    """Why a row is missing (the floor without a compiler)."""
    return list(data['notes'])


SECTION = Section('typed', measure_typed, typed_rows, typed_errors, typed_notes, order=40)

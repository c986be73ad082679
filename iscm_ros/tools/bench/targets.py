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

"""The figures of each section as table rows: value, ratio to the baseline, target, PASS/FAIL."""

from __future__ import annotations

import math
from typing import Any, Callable, Optional

from iscm_ros.interface import STATE_TOPICS

#: One table row (also the JSON ``rows``).
Row = dict[str, Any]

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
#: Runs measured for comparison, without targets of their own.
REFERENCE_NODES = ('baseline', 'floor', 'floor_corner', 'floor_python')
#: Context, not a property of the node: no ratio, no target.
CONTEXT_FIGURES = (
    ('other_load_cores', 'CPU of everything else on the machine', 'cores', '{:.2f}'),
)
KINEMATICS_FIGURES = (
    # label, key, unit, format, target, limit
    ('solve_state (closed form, scalar)', 'scalar_us', 'us/state', '{:.3f}', '<= 3 us', 3.0),
    ('solve_states (NumPy, 10^6 samples)', 'vectorised_states_per_s', 'states/s', '{:.3g}',
     '>= 2e7 states/s', 2e7),
    ('MultibodySolver.solve (numerical, warm)', 'numerical_us', 'us/state', '{:.1f}',
     None, None),
    ('numerical / closed form', 'numerical_over_scalar', 'x', '{:.1f}', '>= 20 x', 20.0),
)


def make_row(section: str, subject: str, figure: str, key: str, value: float, unit: str,
             text: str, ratio: Optional[float] = None, target: Optional[str] = None,
             passed: Optional[bool] = None) -> Row:
    """Return one row; ``target`` and ``passed`` None for a figure without a target."""
    return {'section': section, 'subject': subject, 'figure': figure, 'key': key,
            'value': value, 'unit': unit, 'text': text, 'ratio': ratio, 'target': target,
            'pass': passed}


def passes(text: str, value: float, limit: float) -> bool:
    """Judge ``value`` against ``limit``: at least it when ``text`` says ``>=``, else at most."""
    return value >= limit if text.startswith('>=') else value <= limit


def _ratio(value: float, base: float) -> float:
    return value / base if base else math.nan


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


def kinematics_rows(kinematics: dict[str, float]) -> list[Row]:
    """Rows of the kinematics timings, each with its target where it has one."""
    rows = []
    for label, key, unit, fmt, target, limit in KINEMATICS_FIGURES:
        value = kinematics[key]
        subject = ('iscm_ros.kinematics.multibody' if key == 'numerical_us'
                   else 'iscm_ros.kinematics.closed_form')
        rows.append(make_row('kinematics', subject, label, key, value, unit, fmt.format(value),
                             target=target,
                             passed=None if target is None else passes(target, value, limit)))
    return rows


def node_rows(nodes: list[dict[str, Any]],
              targets_at: Callable[[float], dict[str, Any]] = node_targets) -> list[Row]:
    """Rows of the node runs: every figure, its ratio to the baseline, ``targets_at(rate)``."""
    rows = []
    for run in nodes:
        base = next((b for b in nodes if b['node'] == 'baseline'
                     and b['rate'] == run['rate']), None)
        targets = targets_at(run['rate']) if run['node'] not in REFERENCE_NODES else {}
        subject = run['node'] + (f' ({run["executor"]})' if run.get('executor') else '')
        section = f'node @ {run["rate"]:g} Hz'
        topics = len(run.get('topic_rates_hz', ())) or len(STATE_TOPICS)
        for key, label, unit, fmt in NODE_FIGURES + CONTEXT_FIGURES:
            value = run.get(key, math.nan)
            text = fmt.format(value)
            figure = label
            if key == 'achieved_rate_hz':
                text += f' ({100.0 * run.get("achieved_rate_fraction", math.nan):.2f} %)'
                figure = f'achieved rate (slowest of {topics} topics)'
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
                    passed = passes(target, measure(run, base), limit)
            rows.append(make_row(section, subject, figure, key, value, unit, text, ratio,
                                 target, passed))
    return rows


def node_errors(nodes: list[dict[str, Any]]) -> list[str]:
    """One line per node run that could not be measured, with the tail of its stderr."""
    return [f'ERROR {run["node"]} @ {run["rate"]:g} Hz: {run["error"]}; '
            f'stderr: {run.get("stderr_tail", "").strip()[-300:]}'
            for run in nodes if 'error' in run]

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
The MacPherson section: corner kinematics timings and macpherson_node runs.

Kinematics, on the default corner of macpherson_node (= config/macpherson.yaml):
:meth:`~iscm_ros.suspension.MacPhersonCorner.state` (forward, scalar),
:meth:`~iscm_ros.suspension.MacPhersonCorner.state_at_wheel_travel` (Newton,
scalar) and :meth:`~iscm_ros.suspension.MacPhersonCorner.states` (NumPy, 10^6
samples), each with its ratio to the ISCM closed form of the same corner
(:func:`~iscm_ros.kinematics.solve_state` / ``solve_states``) timed in the same run.

Node: macpherson_node measured exactly as iscm_node is (:func:`.node_run.measure_node`,
its own process and domain, ``config/macpherson.yaml``, ``-p publish_rate:=...``), on
joint_states and its ten Float64 topics, once per rate and executor of the run, with
iscm_node's targets, next to the corner baseline at the same rate (``baseline
--corner``: macpherson_node's job, the same file and topics, done the straightforward way;
the table's subject ``baseline (corner)``).
"""

from __future__ import annotations

from typing import Any, Callable, Optional

from iscm_ros.interface import MACPHERSON_FLOAT_TOPICS
from iscm_ros.tools.bench.files import default_params_file, macpherson_command
from iscm_ros.tools.bench.node_run import measure_node, Runs
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.sections.kinematics import best_time
from iscm_ros.tools.bench.targets import make_row, node_errors, node_rows, passes, Row
import numpy as np

#: The section's baseline: ``baseline`` in its macpherson_node mode.
BASELINE_MODE = '--corner'
#: Its subject in the table (its runs stay ``node: 'baseline'``, as the ratios find it).
BASELINE_SUBJECT = 'baseline (corner)'
VECTOR_SAMPLES = 1_000_000
SCALAR_SAMPLES = 1000
FIGURES = (
    # label, key, unit, format, baseline key, target, limit
    ('MacPhersonCorner.state (scalar)', 'state_us', 'us/state', '{:.3f}', 'solve_state_us',
     '<= 5 us', 5.0),
    ('MacPhersonCorner.state_at_wheel_travel (scalar)', 'state_at_wheel_travel_us',
     'us/state', '{:.3f}', 'solve_state_us', '<= 10 us', 10.0),
    ('MacPhersonCorner.states (NumPy, 10^6 samples)', 'states_per_s', 'states/s', '{:.3g}',
     'solve_states_per_s', '>= 5e6 states/s', 5e6),
    ('solve_state of its ISCM (baseline, scalar)', 'solve_state_us', 'us/state', '{:.3f}',
     None, None, None),
    ('solve_states of its ISCM (baseline, NumPy)', 'solve_states_per_s', 'states/s', '{:.3g}',
     None, None, None),
)


def bench_corner() -> dict[str, float]:
    """Time the corner's kinematics and, as the baseline, the closed form of its ISCM."""
    from iscm_ros.kinematics import Geometry, solve_state, solve_states
    from iscm_ros.parameters.macpherson_node import build_config

    corner = build_config({}).corner
    geometry = Geometry(corner.ground_length, corner.crank_length, corner.slider_offset,
                        corner.assembly_branch)
    low, high = corner.lower_arm_angle_range
    angles = [float(a) for a in np.linspace(low, high, SCALAR_SAMPLES)]
    shortest, longest = corner.wheel_travel_range
    travels = [float(t) for t in np.linspace(shortest, longest, SCALAR_SAMPLES)]
    crank_angles = [corner.design_crank_angle + a for a in angles]

    def states_of(function: Callable[[float], Any], inputs: list[float]) -> Callable[[], None]:
        def run() -> None:
            for value in inputs:
                function(value)
        return run

    per_state = {key: best_time(run, number=10, repeat=5) / SCALAR_SAMPLES for key, run in (
        ('state_us', states_of(corner.state, angles)),
        ('state_at_wheel_travel_us', states_of(corner.state_at_wheel_travel, travels)),
        ('solve_state_us', states_of(lambda a: solve_state(geometry, a, 1.0, 0.0),
                                     crank_angles)))}
    samples = np.linspace(low, high, VECTOR_SAMPLES)
    corner.states(samples[:1000])  # first-call costs
    solve_states(geometry, samples[:1000] + corner.design_crank_angle, 1.0, 0.0)
    states_s = best_time(lambda: corner.states(samples), number=1, repeat=5)
    crank_samples = samples + corner.design_crank_angle
    solve_states_s = best_time(lambda: solve_states(geometry, crank_samples, 1.0, 0.0),
                               number=1, repeat=5)
    result = {key: value * 1e6 for key, value in per_state.items()}
    result['states_per_s'] = VECTOR_SAMPLES / states_s
    result['solve_states_per_s'] = VECTOR_SAMPLES / solve_states_s
    return result


def macpherson_runs(settings: dict[str, Any]) -> list[tuple[str, list[str], Optional[str]]]:
    """Return (node, command, executor) of one rate: the corner baseline, macpherson_node."""
    return [('baseline', settings['baseline_command'] + [BASELINE_MODE], None)] + [
        ('macpherson_node', macpherson_command(), executor)
        for executor in settings['executors']]


def measure_macpherson_nodes(settings: dict[str, Any]) -> list[dict[str, Any]]:
    """Run the corner baseline, then macpherson_node per executor, at each rate."""
    runs = Runs()
    corner_params = default_params_file('macpherson.yaml')
    for rate in settings['rates']:
        for name, command, executor in macpherson_runs(settings):
            runs.keep(measure_node(command, corner_params, rate, settings['duration'],
                                   settings['warmup'], executor=executor,
                                   avoid_domains=runs.used,
                                   float_topics=MACPHERSON_FLOAT_TOPICS), name, rate, executor)
    return runs.nodes


def measure_suspension(settings: dict[str, Any]) -> dict[str, Any]:
    """Measure the section: the corner kinematics, then the node runs."""
    return {'kinematics': bench_corner(), 'nodes': measure_macpherson_nodes(settings)}


def suspension_rows(data: dict[str, Any]) -> list[Row]:
    """Rows of the section: kinematics with targets and ratios, then the node runs."""
    kinematics = data['kinematics']
    rows = []
    for label, key, unit, fmt, base_key, target, limit in FIGURES:
        value = kinematics[key]
        ratio = None if base_key is None else value / kinematics[base_key]
        rows.append(make_row('suspension', 'iscm_ros.suspension' if base_key else
                             'iscm_ros.kinematics.closed_form', label, key, value, unit,
                             fmt.format(value), ratio=ratio, target=target,
                             passed=None if target is None else passes(target, value, limit)))
    for row in node_rows(data['nodes']):
        row['section'] = 'macpherson ' + row['section']
        if row['subject'] == 'baseline':  # not iscm_node's baseline: say which one
            row['subject'] = BASELINE_SUBJECT
        rows.append(row)
    return rows


def suspension_errors(data: dict[str, Any]) -> list[str]:
    """One line per node run of the section that could not be measured."""
    return node_errors(data['nodes'])


SECTION = Section('suspension', measure_suspension, suspension_rows, suspension_errors, order=30)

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
Smoke test of iscm-bench: one tiny real run, every figure present and finite.

Runs the bench the way a user does (its own process, real DDS, the node and the
baseline each in their own process on a random domain) with the smallest
settings.  It checks the report's shape, never the performance targets: timing
figures depend on the machine.
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

from iscm_ros.interface import FLOAT_TOPICS, JOINT_STATES_TOPIC, MACPHERSON_FLOAT_TOPICS
from iscm_ros.tools import bench
from iscm_ros.tools.bench import sections as sections_module
from iscm_ros.tools.bench.files import baseline_command, default_params_file
from iscm_ros.tools.bench.files import ros_environment as bench_environment
from iscm_ros.tools.bench.floor import build_floor
from iscm_ros.tools.bench.node_run import measure_node
from iscm_ros.tools.bench.sections import suspension
from iscm_ros.tools.bench.sections.drive import JointStateFeed
from macpherson_harness import (assert_floats_are_the_library,
                                assert_joint_states_are_the_corner_on_the_shaker, file_config,
                                subscribe_all)
import pytest
from ros_harness import Listener, NodeProcess

pytestmark = pytest.mark.ros

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NODE_KEYS = ('achieved_rate_hz', 'achieved_rate_fraction', 'period_dev_p50_ms',
             'period_dev_p99_ms', 'period_dev_max_ms', 'cpu_cores', 'latency_p50_ms',
             'latency_p99_ms')
KINEMATICS_KEYS = ('scalar_us', 'vectorised_states_per_s', 'numerical_us',
                   'numerical_over_scalar')
SUSPENSION_KEYS = ('state_us', 'state_at_wheel_travel_us', 'states_per_s', 'solve_state_us',
                   'solve_states_per_s')


def _finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


HAS_COMPILER = shutil.which(os.environ.get('CC', 'cc')) is not None


def run_bench(*sections):
    """Run ``iscm-bench`` on ``sections`` with the smallest settings; its JSON report."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([REPO] + [p for p in env.get('PYTHONPATH', '')
                                                  .split(os.pathsep) if p])
    result = subprocess.run(
        [sys.executable, '-m', 'iscm_ros.tools.bench', '--duration', '1', '--warmup', '0.3',
         '--rates', '200', '--executor', 'events', '--json', '--sections', ','.join(sections)],
        cwd=REPO, env=env, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    report = json.loads(result.stdout)
    for row in report['rows']:
        assert _finite(row['value']), row
        assert row['pass'] in (True, False, None)
    return report


# The smoke run in four parts (each a bench run of its own sections), so that the test
# workers share it.
def test_bench_json_kinematics_nodes_and_suspension_figures_are_finite():
    report = run_bench('kinematics', 'nodes', 'suspension')
    assert set(KINEMATICS_KEYS) <= set(report['kinematics'])
    assert all(_finite(report['kinematics'][key]) for key in KINEMATICS_KEYS), \
        report['kinematics']

    runs = {(run['node'], run['executor']): run for run in report['nodes']}
    assert set(runs) == {('baseline', None), ('iscm_node', 'events')}
    for run in runs.values():
        assert 'error' not in run, run
        assert run['rate'] == 200.0
        assert all(_finite(run[key]) for key in NODE_KEYS), run
        assert set(run['topic_rates_hz']) == set(bench.STATE_TOPICS)
        assert all(rate > 0.0 for rate in run['topic_rates_hz'].values()), run
        assert run['samples'] > 0

    suspension = report['suspension']
    assert all(_finite(suspension['kinematics'][key]) for key in SUSPENSION_KEYS), suspension
    corner_runs = {(run['node'], run['executor']): run for run in suspension['nodes']}
    assert set(corner_runs) == {('baseline', None), ('macpherson_node', 'events')}
    for run in corner_runs.values():
        assert 'error' not in run, run
        assert all(_finite(run[key]) for key in NODE_KEYS), run
        assert all(rate > 0.0 for rate in run['topic_rates_hz'].values()), run
        # The corner baseline too: macpherson_node's eleven topics.
        assert set(run['topic_rates_hz']) == {JOINT_STATES_TOPIC, *MACPHERSON_FLOAT_TOPICS}
    assert '--corner' in corner_runs['baseline', None]['command']

    rows = report['rows']
    node_rows = [row for row in rows if row['subject'] == 'iscm_node (events)'
                 and row['section'] == 'node @ 200 Hz']
    assert {row['key'] for row in node_rows} == {
        key for key, *_ in bench.NODE_FIGURES + bench.CONTEXT_FIGURES}
    ratio_keys = {key for key, *_ in bench.NODE_FIGURES}
    for row in node_rows:
        if row['key'] in ratio_keys:
            assert _finite(row['ratio']), row
    # Kinematics targets are reported; 200 Hz has no node targets.
    assert [row['pass'] is not None for row in rows if row['section'] == 'kinematics'] \
        == [True, True, False, True]
    assert [row['pass'] is not None for row in rows if row['section'] == 'suspension'] \
        == [True, True, True, False, False]
    assert [_finite(row['ratio']) for row in rows if row['section'] == 'suspension'] \
        == [True, True, True, False, False]
    assert any(row['subject'] == 'macpherson_node (events)' for row in rows)
    assert {row['subject'] for row in rows if row['section'] == 'macpherson node @ 200 Hz'} \
        == {'baseline (corner)', 'macpherson_node (events)'}
    # 200 Hz has no node targets.
    assert all(row['pass'] is None for row in rows
               if row['section'] not in ('kinematics', 'suspension'))
    assert all(run['subscriber'] == 'raw' for run in report['nodes'])


def test_bench_json_typed_figures_are_finite():
    """Typed subscribers: the same runs plus the C floor, all on every topic of the node."""
    report = run_bench('typed')
    rows = report['rows']
    typed = report['typed']
    typed_runs = {(run['node'], run['executor']): run for run in typed['nodes']}
    expected = {('baseline', None), ('iscm_node', 'events'), ('baseline_corner', None),
                ('macpherson_node', 'events'), ('floor_python', None)}
    assert set(typed_runs) == expected | (
        {('floor', None), ('floor_corner', None)} if HAS_COMPILER else set())
    assert typed['notes'] == ([] if HAS_COMPILER else [typed['notes'][0]])
    for (name, _), run in typed_runs.items():
        assert 'error' not in run, run
        assert run['subscriber'] == 'typed'
        assert all(_finite(run[key]) for key in NODE_KEYS), run
        assert set(run['topic_rates_hz']) == {JOINT_STATES_TOPIC, *(
            MACPHERSON_FLOAT_TOPICS if name in ('baseline_corner', 'macpherson_node',
                                                'floor_corner')
            else FLOAT_TOPICS)}
        assert all(rate > 0.0 for rate in run['topic_rates_hz'].values()), run
    floor_rows = [row for row in rows if row['key'] == 'cpu_over_floor']
    python_floor = 'CPU / floor (Python, rclpy, 7 topics)'
    expected = {('baseline', python_floor), ('iscm_node (events)', python_floor)}
    if HAS_COMPILER:
        expected |= {('baseline', 'CPU / floor (C, rcl, 7 topics)'),
                     ('iscm_node (events)', 'CPU / floor (C, rcl, 7 topics)'),
                     ('floor (Python, rclpy, 7 topics)', 'CPU / floor (C, rcl, 7 topics)'),
                     ('macpherson_node (events)', 'CPU / floor (C, rcl, 11 topics)'),
                     ('baseline (corner)', 'CPU / floor (C, rcl, 11 topics)')}
    assert {(row['subject'], row['figure']) for row in floor_rows} == expected
    assert all(_finite(row['value']) and row['pass'] is None for row in floor_rows)


def test_bench_json_drive_figures_are_finite():
    report = run_bench('drive')
    rows = report['rows']
    # Driven by the bench's JointState feed: every output carries an input stamp.
    drive_runs = {(run['node'], run['executor']): run for run in report['drive']['nodes']}
    assert set(drive_runs) == {('baseline', None), ('iscm_node', 'events'),
                               ('floor_python', None)}
    for run in drive_runs.values():
        assert 'error' not in run, run
        assert run['matched_fraction'] >= 0.99, run
        assert all(_finite(run[key]) for key in NODE_KEYS + ('input_rate_hz',)), run
        assert run['samples'] > 0
    drive_rows = [row for row in rows if row['section'] == 'drive node @ 200 Hz']
    assert {row['key'] for row in drive_rows} == {
        key for key, *_ in bench.NODE_FIGURES + bench.CONTEXT_FIGURES} | {'input_rate_hz'}
    assert {row['subject'] for row in drive_rows} == {'baseline', 'iscm_node (events)',
                                                      'floor (Python, rclpy, relay)'}
    assert all(row['pass'] is None for row in drive_rows if row['subject'].startswith('floor'))


def test_bench_json_ride_figures_are_finite():
    report = run_bench('quarter_car', 'ride')
    rows = report['rows']
    assert {row['section'] for row in rows} == {'quarter_car', 'ride @ 200 Hz'}
    # The ride library's run has its target at any rate (10 s of road, not a node rate).
    assert all(row['pass'] is not None for row in rows if row['section'] == 'quarter_car'
               and 'CPU' in row['figure'])
    assert all(row['pass'] is None for row in rows if row['section'] != 'quarter_car')


def test_the_sections_are_the_files_of_bench_sections_in_their_documented_order():
    keys = [section.key for section in bench.SECTIONS]
    first = ['kinematics', 'nodes', 'suspension', 'typed', 'drive']
    assert [key for key in keys if key in first] == first
    folder = os.path.dirname(sections_module.__file__)
    assert sorted(keys) == sorted(name[:-3] for name in os.listdir(folder)
                                  if name.endswith('.py') and not name.startswith('_'))
    # A new section file is documented in docs/performance.md: a row of the section table
    # (Method) and its key in the options.
    with open(os.path.join(REPO, 'docs', 'performance.md'), encoding='utf-8') as stream:
        text = stream.read()
    assert re.findall(r'^\| `([a-z_]+)` \|', text, re.MULTILINE) == keys
    assert re.findall(r'`--sections ([a-z_]+(?:,[a-z_]+)+)`', text) == [','.join(keys)]


@pytest.fixture
def section_root(tmp_path, monkeypatch):
    """Put a folder on ``sys.path`` for throw-away packages; forget their modules after."""
    monkeypatch.setattr(sys, 'path', [str(tmp_path)] + sys.path)
    before = set(sys.modules)
    yield tmp_path
    for name in set(sys.modules) - before:
        del sys.modules[name]


def _section_package(root, name, files):
    package = root / name
    package.mkdir()
    (package / '__init__.py').write_text('')
    for module, text in files.items():
        (package / f'{module}.py').write_text(text)
    return name, [str(package)]


SECTION_FILE = (
    'from iscm_ros.tools.bench.section import Section\n'
    'SECTION = Section({key!r}, lambda settings: {{}}, lambda data: [], order={order})\n')


def test_a_new_section_is_one_file_found_in_its_order(section_root):
    name, path = _section_package(section_root, 'sections_one_file', {
        'ride': SECTION_FILE.format(key='ride', order=60),
        'another': SECTION_FILE.format(key='another', order=70),
        'zeroth': SECTION_FILE.format(key='zeroth', order=5),
        '_helper': 'VALUE = 1\n'})
    found = sections_module.discover(name, path)
    assert [section.key for section in found] == ['zeroth', 'ride', 'another']


@pytest.mark.parametrize('files, reason', [
    ({'helper': 'VALUE = 1\n'}, 'sections_bad_0.helper: a module of sections_bad_0 must end '
     'with SECTION = Section(...)'),
    ({'one': SECTION_FILE.format(key='ride', order=60),
      'two': SECTION_FILE.format(key='ride', order=70)},
     "sections_bad_1.two: section key 'ride' is already that of sections_bad_1.one"),
])
def test_a_module_that_is_no_section_is_refused_by_name(section_root, files, reason):
    index = 0 if 'helper' in files else 1
    name, path = _section_package(section_root, f'sections_bad_{index}', files)
    with pytest.raises(ImportError) as raised:
        sections_module.discover(name, path)
    assert str(raised.value).startswith(reason)


def test_drive_feed_catches_a_node_that_does_not_follow():
    """A node on its own timer (the plain baseline) publishes no input stamp: matched 0."""
    run = measure_node(baseline_command(), default_params_file(), 200.0, 1.0, 0.3,
                       feed=lambda node: JointStateFeed(node, 200.0))
    assert 'error' not in run, run
    assert run['samples'] > 0 and run['matched_fraction'] == 0.0


def test_corner_baseline_publishes_the_library_corner_at_its_wheel_travel(domain):
    """The MacPherson section's baseline, started as the bench starts it: all eleven topics."""
    runs = suspension.macpherson_runs({'baseline_command': baseline_command(),
                                       'executors': ['events']})
    assert [(name, executor) for name, _, executor in runs] == [
        ('baseline', None), ('macpherson_node', 'events')]
    params_file = default_params_file('macpherson.yaml')
    # measure_node's arguments and environment, at a rate the listener keeps up with.
    node = NodeProcess(domain, params_file=params_file, parameters={'publish_rate': 100.0},
                       executable=runs[0][1])
    assert node.args == baseline_command() + ['--corner', '--ros-args', '--params-file',
                                              params_file, '-p', 'publish_rate:=100.0']
    node.env = bench_environment(domain)
    topics = ('/' + JOINT_STATES_TOPIC,) + tuple(f'/{topic}' for topic in
                                                 MACPHERSON_FLOAT_TOPICS)
    with Listener(domain) as listener:
        subscribe_all(listener, '')
        with node:
            assert listener.wait_for(lambda: all(len(listener.received(topic)) >= 80
                                                 for topic in topics), timeout=30.0), \
                {topic: len(listener.received(topic)) for topic in topics}
            assert node.stop()[0] == 0, node.stderr[-2000:]
        joint_states = listener.received('/' + JOINT_STATES_TOPIC)
        floats = {topic: [message.data for message in listener.received(f'/{topic}')]
                  for topic in MACPHERSON_FLOAT_TOPICS}

    corner = file_config(params_file).corner
    # Joint names, positions, chain-rule velocities, the shaker's phase at each stamp.
    assert_joint_states_are_the_corner_on_the_shaker(joint_states, corner)
    # Every value is the library's corner state at a published lower-arm angle, tick by
    # tick, in order (the topics may start a few ticks apart; the odd message may be lost).
    assert_floats_are_the_library(floats, joint_states, corner, minimum=60, tolerance=1e-9)


def test_suspension_rows_read_macpherson_node_against_the_corner_baseline():
    """The section's baseline rows say which baseline; the CPU target is against it."""
    figures = {'achieved_rate_hz': 999.0, 'achieved_rate_fraction': 0.999,
               'period_dev_p50_ms': 0.01, 'period_dev_p99_ms': 0.1, 'period_dev_max_ms': 1.0,
               'cpu_cores': 0.6, 'latency_p50_ms': 0.05, 'latency_p99_ms': 0.2,
               'other_load_cores': 0.1}
    data = {'kinematics': dict.fromkeys(SUSPENSION_KEYS, 1.0), 'nodes': [
        dict(figures, node='baseline', rate=1000.0, executor=None),
        dict(figures, node='macpherson_node', rate=1000.0, executor='events', cpu_cores=0.18)]}
    rows = [row for row in suspension.suspension_rows(data)
            if row['section'] == 'macpherson node @ 1000 Hz']
    assert {row['subject'] for row in rows} == {'baseline (corner)', 'macpherson_node (events)'}
    cpu = next(row for row in rows if row['key'] == 'cpu_cores'
               and row['subject'] == 'macpherson_node (events)')
    assert cpu['ratio'] == pytest.approx(0.3)
    assert cpu['target'] == '<= 0.35 x baseline' and cpu['pass'] is True


def test_floor_builds_and_refuses_bad_arguments():
    """With a C compiler the floor builds; it names the bad argument and exits 1."""
    with tempfile.TemporaryDirectory() as directory:
        build = build_floor(directory)
        if not HAS_COMPILER:
            assert build.executable is None and 'compiler' in build.reason
            return
        assert build.executable is not None, build.reason
        result = subprocess.run([build.executable, '0', '10', 'joint_states', 'a', 'x'],
                                capture_output=True, text=True, timeout=30)
    assert result.returncode == 1
    assert 'RATE_HZ = 0' in result.stderr


@pytest.mark.parametrize('args', [['0', '10', 'joint_states', 'a', 'x'],
                                  ['1000', '0', 'joint_states', 'a'], ['1000'],
                                  ['--relay', '1000', '10']])
def test_python_floor_refuses_bad_arguments(args):
    """The Python floor names what is wrong with its arguments and exits 1."""
    result = subprocess.run([sys.executable, '-m', 'iscm_ros.tools.bench.python_floor'] + args,
                            capture_output=True, text=True, timeout=60,
                            env=bench_environment(0))
    assert result.returncode == 1
    assert result.stderr.startswith('python_floor: ') and 'need RATE_HZ > 0' in result.stderr


def test_bench_table_lists_every_figure():
    """The text table renders every row of a report, with a ratio and a result column."""
    report = {
        'settings': {'duration': 1.0, 'warmup': 0.5},
        'machine': {'nproc': 2, 'cpu_model': 'test CPU', 'python': '3', 'rmw': 'rmw'},
        'kinematics': {'scalar_us': 1.0, 'vectorised_states_per_s': 3e7,
                       'numerical_us': 100.0, 'numerical_over_scalar': 100.0},
        'nodes': [],
    }
    figures = {'achieved_rate_hz': 999.0, 'achieved_rate_fraction': 0.999,
               'period_dev_p50_ms': 0.01, 'period_dev_p99_ms': 0.1, 'period_dev_max_ms': 1.0,
               'cpu_cores': 0.3, 'latency_p50_ms': 0.05, 'latency_p99_ms': 0.2,
               'other_load_cores': 0.1}
    report['nodes'].append(dict(figures, node='baseline', rate=1000.0, executor=None))
    report['nodes'].append(dict(figures, node='iscm_node', rate=1000.0, executor='events',
                                cpu_cores=0.09))
    report['rows'] = bench.evaluate(report)
    table = bench.format_table(report)
    lines = table.splitlines()
    assert 'test CPU' in lines[0]
    assert 'result' in lines[1] and '/ baseline' in lines[1]
    for _, label, _, _ in bench.NODE_FIGURES:
        assert sum(label in line for line in lines) == 2  # baseline and iscm_node
    cpu_line = next(line for line in lines if 'iscm_node' in line and 'CPU' in line)
    assert '0.30x' in cpu_line and 'PASS' in cpu_line
    rate_line = next(line for line in lines if 'iscm_node' in line and 'achieved' in line)
    assert 'PASS' in rate_line
    assert lines[-1] == 'targets: 7/7 PASS'


def test_bench_table_typed_section_reads_cpu_against_the_floor():
    """Typed rows: each node's CPU over the floor's; iscm_node's 1 kHz target is 1.3x."""
    figures = {'achieved_rate_hz': 999.0, 'achieved_rate_fraction': 0.999,
               'period_dev_p50_ms': 0.01, 'period_dev_p99_ms': 0.1, 'period_dev_max_ms': 1.0,
               'cpu_cores': 0.5, 'latency_p50_ms': 0.05, 'latency_p99_ms': 0.2,
               'other_load_cores': 0.1}
    nodes = [dict(figures, node='baseline', rate=1000.0, executor=None),
             dict(figures, node='iscm_node', rate=1000.0, executor='events', cpu_cores=0.12),
             dict(figures, node='floor', rate=1000.0, executor=None, cpu_cores=0.1),
             dict(figures, node='baseline_corner', rate=1000.0, executor=None, cpu_cores=1.0),
             dict(figures, node='macpherson_node', rate=1000.0, executor='events',
                  cpu_cores=0.3),
             dict(figures, node='floor_corner', rate=1000.0, executor=None, cpu_cores=0.15),
             dict(figures, node='floor_python', rate=1000.0, executor=None, cpu_cores=0.08)]
    report = {'settings': {'duration': 1.0, 'warmup': 0.5},
              'machine': {'nproc': 2, 'cpu_model': 'test CPU', 'python': '3', 'rmw': 'rmw'},
              'typed': {'rate': 1000.0, 'nodes': nodes, 'notes': ['NOTE floor skipped: why']}}
    report['rows'] = bench.evaluate(report)
    over = {row['subject']: row for row in report['rows'] if row['key'] == 'cpu_over_floor'
            and 'Python' not in row['figure']}
    assert set(over) == {'baseline', 'iscm_node (events)', 'macpherson_node (events)',
                         'floor (Python, rclpy, 7 topics)', 'baseline (corner)'}
    # rclpy's floor: what the same seven messages cost through rclpy alone; no target.
    over_python = {row['subject']: row for row in report['rows']
                   if row['figure'] == 'CPU / floor (Python, rclpy, 7 topics)'}
    assert set(over_python) == {'baseline', 'iscm_node (events)'}
    assert over_python['iscm_node (events)']['value'] == pytest.approx(1.5)
    assert over_python['iscm_node (events)']['pass'] is None
    assert over['floor (Python, rclpy, 7 topics)']['value'] == pytest.approx(0.8)
    assert over['floor (Python, rclpy, 7 topics)']['pass'] is None
    # Each node against the floor of its own messages: macpherson_node's eleven topics.
    assert over['macpherson_node (events)']['value'] == pytest.approx(2.0)
    assert over['macpherson_node (events)']['figure'] == 'CPU / floor (C, rcl, 11 topics)'
    assert over['macpherson_node (events)']['pass'] is None
    assert over['baseline']['value'] == pytest.approx(5.0) and over['baseline']['pass'] is None
    assert over['iscm_node (events)']['value'] == pytest.approx(1.2)
    assert over['iscm_node (events)']['pass'] is True
    floor_cpu = next(row for row in report['rows'] if row['key'] == 'cpu_cores'
                     and row['subject'] == 'floor (C, rcl, 7 topics)')
    assert floor_cpu['pass'] is None and floor_cpu['ratio'] == pytest.approx(0.2)
    table = bench.format_table(report)
    assert 'NOTE floor skipped: why' in table
    # macpherson_node has iscm_node's node targets, its CPU against the corner baseline.
    corner_cpu = next(row for row in report['rows'] if row['key'] == 'cpu_cores'
                      and row['subject'] == 'macpherson_node (events)')
    assert corner_cpu['ratio'] == pytest.approx(0.3) and corner_cpu['pass'] is True
    assert table.splitlines()[-1] == 'targets: 9/9 PASS'

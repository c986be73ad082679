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
Reliability of iscm_node over real DDS: bad input, runtime sets, clock, shutdown.

The node runs in its own process (ros_harness: random domain, localhost
discovery).  Four promises are checked:

* bad input at start-up (parameter file or ``-p``) ends the node with a
  non-zero status and ONE clear error line naming the parameter, the value
  and the rule, never a traceback;
* a runtime parameter set that would make the mechanism invalid is refused
  with a reason, and the node keeps publishing valid data without a gap;
* no message is ever invalid: every JointState/Float64 received by any test
  here is finite and the JointState loop closes for the geometry in force;
* the crank angle is the closed form of the clock (sim time, backward and
  forward jumps), and SIGINT/SIGTERM end the node promptly (STOP_DEADLINE) with status 0.

A module-level tally (:data:`STATS`) is printed at the end (``pytest -s``).

Non-atomic ``set_parameters`` (documented by
:func:`test_non_atomic_set_applies_one_parameter_at_a_time`): rclpy's
parameter service applies the list one parameter at a time, in order, each
validated against the values in force at that moment.  A pair valid only
together must therefore be sent with ``set_parameters_atomically``; sent
non-atomically it is applied partially when its first member is invalid on
its own.
"""

import collections
from fractions import Fraction
import math
import random
import re
import signal
import subprocess
import time

from builtin_interfaces.msg import Time
from helpers import angle_difference
from iscm_ros.interface import FLOAT_TOPICS, MAX_PUBLISH_RATE
from iscm_ros.kinematics import Geometry, loop_closure_residual, MechanismState, solve_state
from iscm_ros.parameters import MAX_CRANK_VELOCITY, PARAMETERS
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from ros_harness import (assert_matches_kinematics, get_parameters, Listener, NodeProcess,
                         random_domain_id, run_node_to_exit, set_parameters, stamp_ns)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.ros

DEFAULT = Geometry()
DEFAULTS = {spec.name: spec.default for spec in PARAMETERS}
OMEGA = 15.0
NAN = float('nan')
INF = float('inf')
PI = Fraction('3.14159265358979323846264338327950288419716939937510')

#: The tally printed at the end of the module.
STATS = collections.Counter()
SHUTDOWN_TIMES = collections.defaultdict(list)
#: An error line of the node: a FATAL/ERROR log line or any line saying 'error'.
ERROR_LINE = re.compile(r'FATAL|error', re.IGNORECASE)
#: Output of an exception escaping into rclpy (the EventsExecutor logs those itself).
EXCEPTION_MARKS = ('Traceback', 'Exception in', 'Error occurred at')


@pytest.fixture(scope='module', autouse=True)
def summary():
    """Print the numbers of the whole module once it has run (shown by ``pytest -s``)."""
    yield
    lines = [
        '',
        '=== iscm_node reliability summary ===',
        f"bad start-up inputs tried: {STATS['startup_tried']}, refused with one clear "
        f"line: {STATS['startup_clear']}",
        f"bad runtime parameter sets tried: {STATS['runtime_tried']}, refused: "
        f"{STATS['runtime_refused']}, with a clear reason: {STATS['runtime_clear']}",
        f"messages checked: JointState {STATS['joint_states']}, Float64 {STATS['floats']}; "
        f"invalid seen: {STATS['invalid']}",
    ]
    for case, times in sorted(SHUTDOWN_TIMES.items()):
        lines.append(f'shutdown {case}: n={len(times)} min={min(times):.3f} s '
                     f'max={max(times):.3f} s')
    print('\n'.join(lines))


# --- helpers ----------------------------------------------------------------------------
def rebuilt_state(message) -> MechanismState:
    """Return the MechanismState a JointState carries (accelerations are not in it)."""
    (crank_angle, slider_angle, coupler_length) = message.position
    (crank_velocity, slider_velocity, coupler_velocity) = message.velocity
    return MechanismState(crank_angle, crank_velocity, 0.0, slider_angle, slider_velocity,
                          0.0, coupler_length, coupler_velocity, 0.0)


def is_valid(message, geometries) -> bool:
    """Return True if finite, coupler > 0 and the loop closes for one of ``geometries``."""
    values = list(message.position) + list(message.velocity)
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        return False
    state = rebuilt_state(message)
    return state.coupler_length > 0.0 and any(
        loop_closure_residual(g, state) <= 1e-9 * g.ground_length for g in geometries)


def check_valid(joint_states, geometries=(DEFAULT,), floats=()) -> None:
    """Tally and assert: every message valid for one of the geometries in force."""
    invalid = [m for m in joint_states if not is_valid(m, geometries)]
    invalid_floats = [m for m in floats if not math.isfinite(m.data)]
    STATS['joint_states'] += len(joint_states)
    STATS['floats'] += len(floats)
    STATS['invalid'] += len(invalid) + len(invalid_floats)
    assert not invalid, f'{len(invalid)} invalid JointStates, first: {invalid[0]}'
    assert not invalid_floats, f'{len(invalid_floats)} non-finite Float64s'


def check_all_received(listener: Listener, namespace: str, geometries=(DEFAULT,)) -> None:
    """Run check_valid over everything ``listener`` received in ``namespace``."""
    floats = [m for topic in FLOAT_TOPICS for m in listener.received(f'{namespace}/{topic}')]
    check_valid(listener.received(f'{namespace}/joint_states'), geometries, floats)


#: A wall-clock gap longer than this is a stall of the node, not the host's scheduling:
#: on 2 shared cores a loaded host delays a 100 Hz timer by 50-90 ms now and then, and by
#: several 100 ms under a full suite with a busy core (issue 18).  A timer that a set stops
#: publishes nothing more (wait_for_messages fails); the exact per-period behaviour is
#: proven on a stepped sim clock (test_sim_*).
STALL = 2.0
#: How long a signalled node may take to exit: a stuck shutdown takes forever (the stop
#: kills it after 5 s); a loaded host's teardown of rclpy takes up to ~1.5 s.
STOP_DEADLINE = 4.0


def assert_no_gap(joint_states, rate: float) -> None:
    """Assert increasing stamps and publishing that never stalls (no gap over STALL s)."""
    stamps = [stamp_ns(m) for m in joint_states]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    gaps = [(later - earlier) * 1e-9 for earlier, later in zip(stamps, stamps[1:])]
    assert max(gaps) <= max(STALL, 3.0 / rate), f'gap of {max(gaps):.4f} s at {rate} Hz'


def stamped_between(joint_states, start_ns: int, end_ns: int):
    return [m for m in joint_states if start_ns <= stamp_ns(m) < end_ns]


def window_rate(joint_states) -> float:
    """Messages per second between the first and the last stamp of ``joint_states``."""
    stamps = [stamp_ns(m) for m in joint_states]
    assert len(stamps) >= 2, f'{len(stamps)} messages in the window'
    return (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)


def subscribe_all(listener: Listener, namespace: str) -> None:
    listener.subscribe(f'{namespace}/joint_states', JointState)
    for topic in FLOAT_TOPICS:
        listener.subscribe(f'{namespace}/{topic}', Float64)


def error_lines(output: str) -> list[str]:
    return [line for line in output.splitlines() if ERROR_LINE.search(line)]


def assert_refused_clearly(result, expected: list[str]) -> None:
    """Non-zero exit, exactly one error line containing every ``expected`` text."""
    output = result.stderr + result.stdout
    errors = error_lines(output)
    clear = (result.returncode != 0 and len(errors) == 1
             and all(text in errors[0] for text in expected)
             and not any(mark in output for mark in EXCEPTION_MARKS))
    STATS['startup_tried'] += 1
    STATS['startup_clear'] += clear
    assert result.returncode != 0, output
    assert not any(mark in output for mark in EXCEPTION_MARKS), output
    assert len(errors) == 1, f'expected one error line, got {len(errors)}:\n{output}'
    for text in expected:
        assert text in errors[0], f'{text!r} not in {errors[0]!r}'


# --- start-up ---------------------------------------------------------------------------
def params_text(*lines: str) -> str:
    return '/**:\n  ros__parameters:\n' + ''.join(f'    {line}\n' for line in lines)


GAP = '|ground_length - crank_length|'
BAD_FILES = [
    # lengths zero / negative / nan / inf
    ('ground_length_zero', params_text('ground_length: 0.0'), ['ground_length', '0.0', '> 0']),
    ('ground_length_negative', params_text('ground_length: -0.03'),
     ['ground_length', '-0.03', '> 0']),
    ('crank_length_zero', params_text('crank_length: 0.0'), ['crank_length', '0.0', '> 0']),
    ('crank_length_negative', params_text('crank_length: -0.01'),
     ['crank_length', '-0.01', '> 0']),
    # slider_offset = 0 (coupler line through C) is a valid ISCM since issue 10.
    ('slider_offset_negative', params_text('slider_offset: -0.005'),
     ['slider_offset', '-0.005', '>= 0']),
    ('ground_length_nan', params_text('ground_length: .nan'), ['ground_length', 'nan', 'finite']),
    ('crank_length_inf', params_text('crank_length: .inf'), ['crank_length', 'inf', 'finite']),
    ('slider_offset_minus_inf', params_text('slider_offset: -.inf'),
     ['slider_offset', '-inf', 'finite']),
    # lengths a float cannot square: the solver would divide by zero or overflow
    ('lengths_tiny', params_text('ground_length: 1.0e-200', 'crank_length: 1.0e-201',
                                 'slider_offset: 1.0e-202'), ['ground_length', '1e-200']),
    ('lengths_huge', params_text('ground_length: 1.0e+200', 'crank_length: 1.0e+199',
                                 'slider_offset: 1.0e+198'), ['ground_length', '1e+200']),
    # a geometry that cannot turn fully: slider_offset >= |ground_length - crank_length|
    ('offset_equals_gap', params_text('slider_offset: 0.02'), ['slider_offset', '0.02', GAP]),
    ('offset_above_gap', params_text('slider_offset: 0.025'), ['slider_offset', '0.025', GAP]),
    ('crank_equals_ground', params_text('ground_length: 0.01', 'crank_length: 0.01'),
     ['slider_offset', 'ground_length = 0.01', 'crank_length = 0.01', GAP]),
    ('crank_longer_offset_too_big', params_text('ground_length: 0.01', 'crank_length: 0.03',
                                                'slider_offset: 0.025'),
     ['slider_offset = 0.025', 'crank_length = 0.03', GAP]),
    # assembly branch
    ('branch_unknown', params_text('assembly_branch: left'),
     ['assembly_branch', "'left'", "'positive'", "'negative'"]),
    ('branch_case', params_text('assembly_branch: Positive'),
     ['assembly_branch', "'Positive'", "'positive'"]),
    ('branch_empty', params_text("assembly_branch: ''"), ['assembly_branch', "''", "'positive'"]),
    # publish rate
    ('rate_zero', params_text('publish_rate: 0.0'), ['publish_rate', '0.0', '> 0']),
    ('rate_negative', params_text('publish_rate: -10.0'), ['publish_rate', '-10.0', '> 0']),
    ('rate_nan', params_text('publish_rate: .nan'), ['publish_rate', 'nan', 'finite']),
    ('rate_inf', params_text('publish_rate: .inf'), ['publish_rate', 'inf', 'finite']),
    ('rate_above_max', params_text(f'publish_rate: {MAX_PUBLISH_RATE * 1.5!r}'),
     ['publish_rate', repr(MAX_PUBLISH_RATE * 1.5), repr(MAX_PUBLISH_RATE)]),
    # joint names
    ('joints_two', params_text('joint_names: [a, b]'), ['joint_names', "['a', 'b']", '3']),
    ('joints_four', params_text('joint_names: [a, b, c, d]'),
     ['joint_names', "['a', 'b', 'c', 'd']", '3']),
    ('joints_empty_list', params_text('joint_names: []'), ['joint_names', '[]']),
    ('joints_duplicate', params_text('joint_names: [a, a, b]'),
     ['joint_names', "['a', 'a', 'b']", 'distinct']),
    ('joints_empty_name', params_text("joint_names: [a, '', c]"),
     ['joint_names', "['a', '', 'c']", 'empty']),
    ('joints_blank_name', params_text("joint_names: [a, ' ', c]"),
     ['joint_names', "['a', ' ', 'c']", 'empty']),
    ('joints_mixed_types', params_text('joint_names: [a, 1, c]'), ['joint_names']),
    ('joints_not_a_list', params_text('joint_names: 5'), ['joint_names', '5', 'list of strings']),
    # wrong types
    ('rate_integer', params_text('publish_rate: 50'), ['publish_rate', '50', 'double', '50.0']),
    ('length_string', params_text('ground_length: abc'), ['ground_length', "'abc'", 'double']),
    ('length_quoted_number', params_text("crank_length: '0.01'"),
     ['crank_length', "'0.01'", 'double']),
    ('length_integer', params_text('crank_length: 1'), ['crank_length', '1', 'double']),
    ('length_array', params_text('ground_length: [0.03]'), ['ground_length', '[0.03]', 'double']),
    ('velocity_bool', params_text('crank_velocity: true'), ['crank_velocity', 'True', 'double']),
    ('velocity_too_big', params_text('crank_velocity: 20000.0'),
     ['crank_velocity', '20000.0', '10000.0']),
    ('marker_rate_integer', params_text('marker_rate: 5'), ['marker_rate', '5', 'double']),
    ('executor_unknown', params_text('executor: fast'), ['executor', "'fast'", "'events'"]),
    ('frame_empty', params_text("frame_id: ''"), ['frame_id', "''", 'empty']),
    # files that are not parameter files
    ('file_missing', None, ['{path}', 'No such file']),
    ('yaml_unclosed_flow', params_text('ground_length: [0.03'), ['{path}', 'not valid YAML']),
    ('yaml_tab_indent', '/**:\n\tros__parameters:\n\t\tground_length: 0.03\n',
     ['{path}', 'not valid YAML']),
    ('yaml_bad_mapping', '/**:\n  ros__parameters:\n    a: b: c\n', ['{path}', 'not valid YAML']),
    ('yaml_nested_too_deep', params_text('ground_length: ' + '[' * 2000 + ']' * 2000),
     ['{path}', 'not valid YAML']),
    ('yaml_not_utf8', b'/**:\n  ros__parameters:\n    frame_id: \xff\xfe\n', ['{path}', 'UTF-8']),
    ('yaml_empty', '', ['{path}', 'mapping']),
    ('yaml_a_list', '- ground_length\n- 0.03\n', ['{path}', 'mapping']),
    ('yaml_no_ros_parameters', 'iscm_node:\n  ground_length: 0.03\n',
     ['{path}', 'ros__parameters']),
]


@pytest.mark.parametrize('text, expected',
                         [pytest.param(text, expected, id=name)
                          for name, text, expected in BAD_FILES])
def test_bad_parameter_file_is_refused_with_one_clear_line(domain, tmp_path, text, expected):
    path = tmp_path / 'params.yaml'
    if isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text)
    result = run_node_to_exit(domain, params_file=str(path))
    assert_refused_clearly(result, [e.replace('{path}', str(path)) for e in expected])


BAD_ARGUMENTS = [
    ('publish_rate:=-1.0', ['publish_rate', '-1.0', '> 0']),
    ('publish_rate:=0.0', ['publish_rate', '0.0', '> 0']),
    ('publish_rate:=50', ['publish_rate', '50', 'double']),
    ('publish_rate:=.nan', ['publish_rate', 'nan', 'finite']),
    (f'publish_rate:={MAX_PUBLISH_RATE * 2!r}', ['publish_rate', repr(MAX_PUBLISH_RATE * 2)]),
    ('ground_length:=abc', ['ground_length', "'abc'", 'double']),
    ('ground_length:=0.0', ['ground_length', '0.0', '> 0']),
    ('crank_length:=-.inf', ['crank_length', '-inf', 'finite']),
    ('slider_offset:=0.5', ['slider_offset', '0.5', GAP]),
    ('assembly_branch:=left', ['assembly_branch', "'left'", "'positive'"]),
    ('joint_names:=[a,a,b]', ['joint_names', "['a', 'a', 'b']", 'distinct']),
    ('joint_names:=[a,b]', ['joint_names', "['a', 'b']", '3']),
    ('joint_names:=[a,1,c]', ['joint_names']),
    ('executor:=fast', ['executor', "'fast'", "'events'"]),
]


@pytest.mark.parametrize('argument, expected', BAD_ARGUMENTS, ids=[a for a, _ in BAD_ARGUMENTS])
def test_bad_command_line_value_is_refused_with_one_clear_line(domain, argument, expected):
    # After the installed config file, as a user overrides one value of it.
    try:
        result = run_node_to_exit(domain, timeout=8.0, extra_args=['-p', argument])
    except subprocess.TimeoutExpired as error:
        STATS['startup_tried'] += 1
        pytest.fail(f'-p {argument}: the node ran on instead of refusing it:\n{error.stderr}')
    assert_refused_clearly(result, expected)


def test_unknown_parameter_name_warns_and_runs(domain, tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text(params_text('crank_lenght: 0.012', 'publish_rate: 100.0'))
    namespace = f'/typo{domain}'
    with Listener(domain) as listener, NodeProcess(domain, params_file=str(path),
                                                   namespace=namespace) as node:
        listener.subscribe(f'{namespace}/joint_states', JointState)
        messages = listener.wait_for_messages(f'{namespace}/joint_states', 20)
        status, _ = node.stop()
    assert status == 0, node.stderr
    assert len(messages) >= 20
    warnings = [line for line in node.stderr.splitlines() if 'WARN' in line]
    assert len(warnings) == 1, node.stderr
    assert "'crank_lenght'" in warnings[0] and "'crank_length'" in warnings[0], warnings[0]
    assert not error_lines(node.stderr), node.stderr
    check_valid(messages)
    assert_matches_kinematics(messages)  # the misspelt value is ignored


# --- runtime parameter sets -------------------------------------------------------------
BAD_SETS = [
    # (values, texts the reason must contain)
    ({'slider_offset': 0.025}, ['slider_offset', '0.025']),
    ({'slider_offset': 0.02}, ['slider_offset', '0.02']),
    ({'ground_length': 0.0}, ['ground_length', '0.0']),
    ({'ground_length': NAN}, ['ground_length', 'nan']),
    ({'ground_length': INF}, ['ground_length', 'inf']),
    ({'ground_length': 0.015}, ['ground_length', '0.015']),  # gap 0.005 = slider_offset
    ({'crank_length': -0.01}, ['crank_length', '-0.01']),
    ({'crank_length': 0.025}, ['crank_length', '0.025']),  # gap 0.005 = slider_offset
    ({'slider_offset': -0.001}, ['slider_offset', '-0.001']),
    ({'publish_rate': -1.0}, ['publish_rate', '-1.0']),
    ({'publish_rate': 0.0}, ['publish_rate', '0.0']),
    ({'publish_rate': NAN}, ['publish_rate', 'nan']),
    ({'publish_rate': MAX_PUBLISH_RATE * 2}, ['publish_rate', repr(MAX_PUBLISH_RATE * 2)]),
    ({'publish_rate': 50}, ['publish_rate']),  # integer for a double
    ({'ground_length': 'abc'}, ['ground_length']),
    ({'crank_velocity': NAN}, ['crank_velocity', 'nan']),
    ({'crank_velocity': 1.0e9}, ['crank_velocity']),
    ({'crank_acceleration': -INF}, ['crank_acceleration']),
    ({'marker_rate': -1.0}, ['marker_rate', '-1.0']),
    ({'joint_names': ['x', 'y', 'z']}, ['joint_names', 'read-only']),
    ({'initial_crank_angle': 1.0}, ['initial_crank_angle', 'read-only']),
    ({'assembly_branch': 'negative'}, ['assembly_branch', 'read-only']),
    ({'executor': 'single_threaded'}, ['executor', 'read-only']),
    ({'frame_id': 'map'}, ['frame_id', 'read-only']),
    # rclpy's own reason, which names no parameter (rclpy 7.1 prints an empty list):
    ({'crank_lenght': 0.02}, ['undeclared']),
]


def test_invalid_runtime_sets_are_refused_and_publishing_never_stops(domain):
    namespace = f'/bad{domain}'
    node_name = f'{namespace}/iscm_node'
    failures = []
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace):
        subscribe_all(listener, namespace)
        listener.wait_for_messages(f'{namespace}/joint_states', 20)
        listener.clear()
        for values, expected in BAD_SETS:
            (result,) = set_parameters(listener, node_name, values)
            clear = not result.successful and all(t in result.reason for t in expected)
            STATS['runtime_tried'] += 1
            STATS['runtime_refused'] += not result.successful
            STATS['runtime_clear'] += clear  # names the parameter and the value
            if not clear:
                failures.append(f'{values}: successful={result.successful}, '
                                f'reason={result.reason!r}')
        count = len(listener.received(f'{namespace}/joint_states'))
        listener.wait_for_messages(f'{namespace}/joint_states', count + 50)
        in_force = get_parameters(listener, node_name, list(DEFAULTS))
        messages = listener.received(f'{namespace}/joint_states')
        check_all_received(listener, namespace)
    assert {name: list(v) if name == 'joint_names' else v
            for name, v in in_force.items()} == DEFAULTS
    assert len(messages) > 50
    assert_no_gap(messages, 100.0)
    assert_matches_kinematics(messages)  # the geometry never changed
    assert {m.velocity[0] for m in messages} == {OMEGA}
    assert not failures, 'not refused with a clear reason:\n' + '\n'.join(failures)


@pytest.mark.parametrize('values', [
    {'ground_length': 1.0e200, 'crank_length': 1.0e199, 'slider_offset': 1.0e198},
    {'ground_length': 1.0e-200, 'crank_length': 1.0e-201, 'slider_offset': 1.0e-202},
], ids=['huge', 'tiny'])
def test_lengths_a_float_cannot_square_are_refused_at_runtime(domain, values):
    """Refuse lengths valid by the turning rule on which the solver would fail."""
    namespace = f'/extreme{domain}'
    node_name = f'{namespace}/iscm_node'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace) as node:
        subscribe_all(listener, namespace)
        listener.wait_for_messages(f'{namespace}/joint_states', 10)
        (result,) = set_parameters(listener, node_name, values, atomically=True)
        tally_refusal(result, ['ground_length'])
        count = len(listener.received(f'{namespace}/joint_states'))
        listener.wait_for_messages(f'{namespace}/joint_states', count + 20, timeout=3.0)
        check_all_received(listener, namespace)
        status, _ = node.stop()
    assert not result.successful, f'{values} accepted'
    assert status == 0 and 'Traceback' not in node.stderr, node.stderr


def tally_refusal(result, names) -> None:
    """Count one bad runtime set; clear when refused with a reason naming ``names``."""
    STATS['runtime_tried'] += 1
    STATS['runtime_refused'] += not result.successful
    STATS['runtime_clear'] += not result.successful and any(n in result.reason for n in names)


def timed_set(listener, node_name, values, atomically):
    """Call set_parameters; also return the wall-clock ns before it and after the answer."""
    before = time.time_ns()
    results = set_parameters(listener, node_name, values, atomically=atomically)
    return results, before, time.time_ns()


def geometry_in_force(listener, node_name) -> Geometry:
    values = get_parameters(listener, node_name,
                            ['ground_length', 'crank_length', 'slider_offset',
                             'assembly_branch'])
    return Geometry(**values)


def test_atomic_sets_apply_or_refuse_as_a_whole(domain):
    """Apply pairs valid only together atomically; an invalid pair changes nothing."""
    namespace = f'/atomic{domain}'
    node_name = f'{namespace}/iscm_node'
    topic = f'{namespace}/joint_states'
    steps = [
        # (values, accepted, geometry afterwards)
        # Invalid together (0.025 >= |0.034 - 0.010|) though ground_length alone is valid:
        ({'slider_offset': 0.025, 'ground_length': 0.034}, False, DEFAULT),
        # Each alone invalid (|0.015 - 0.010| and |0.030 - 0.025| are not > 0.005):
        ({'ground_length': 0.015, 'crank_length': 0.025}, True, Geometry(0.015, 0.025, 0.005)),
        # ... and back, again each alone invalid:
        ({'ground_length': 0.030, 'crank_length': 0.010}, True, DEFAULT),
        ({'slider_offset': 0.018, 'ground_length': 0.040}, True, Geometry(0.040, 0.010, 0.018)),
        # slider_offset alone invalid (0.035 >= 0.040 - 0.010), together with 0.050 valid:
        ({'slider_offset': 0.035, 'ground_length': 0.050}, True, Geometry(0.050, 0.010, 0.035)),
        # Invalid together again: nothing changes.
        ({'ground_length': 0.030, 'crank_length': 0.020}, False, Geometry(0.050, 0.010, 0.035)),
    ]
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace):
        subscribe_all(listener, namespace)
        listener.wait_for_messages(topic, 20)
        # The two members of the 'each alone invalid' pair are refused on their own.
        for values in ({'ground_length': 0.015}, {'crank_length': 0.025}):
            (result,) = set_parameters(listener, node_name, values)
            tally_refusal(result, values)
            assert not result.successful, values
        geometry = DEFAULT
        phases = []  # (geometry, start_ns, end_ns): messages stamped in there use geometry
        start = time.time_ns()
        for values, accepted, after in steps:
            (result,), before, answered = timed_set(listener, node_name, values, True)
            if not accepted:
                tally_refusal(result, values)
            assert result.successful == accepted, (values, result.reason)
            if not accepted:
                assert result.reason, values
            assert geometry_in_force(listener, node_name) == after, values
            phases.append((geometry, start, before))
            phases.append(((geometry, after), before, answered))
            geometry, start = after, answered
            # Let the new geometry publish for a while.
            count = len(listener.received(topic))
            listener.wait_for_messages(topic, count + 20)
        phases.append((geometry, start, time.time_ns()))
        messages = listener.received(topic)
        check_all_received(listener, namespace,
                           geometries=(DEFAULT, *(after for _, _, after in steps)))
    assert_no_gap(messages, 100.0)
    for in_force, start, end in phases:
        stamped = stamped_between(messages, start, end)
        if isinstance(in_force, Geometry):
            assert_matches_kinematics(stamped, in_force)
        else:  # during the call: one or the other
            check_valid(stamped, in_force)


def test_non_atomic_set_applies_one_parameter_at_a_time(domain):
    """Show that set_parameters applies its list in order, one parameter at a time."""
    namespace = f'/seq{domain}'
    node_name = f'{namespace}/iscm_node'
    topic = f'{namespace}/joint_states'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace):
        subscribe_all(listener, namespace)
        listener.wait_for_messages(topic, 20)
        # ground_length first (valid with offset 0.005), then slider_offset 0.018, valid with
        # the new ground_length (and, here, also with the old one): both apply.
        results, _, answered = timed_set(
            listener, node_name, {'ground_length': 0.040, 'slider_offset': 0.018}, False)
        assert [r.successful for r in results] == [True, True], [r.reason for r in results]
        first = Geometry(0.040, 0.010, 0.018)
        assert geometry_in_force(listener, node_name) == first
        count = len(listener.received(topic))
        listener.wait_for_messages(topic, count + 20)
        # The dependent member first: slider_offset 0.035 is checked against the ground_length
        # in force (0.040, gap 0.030) and refused; ground_length 0.050 is then applied alone.
        # The set is applied partially -- send such pairs with set_parameters_atomically.
        results, before, answered_2 = timed_set(
            listener, node_name, {'slider_offset': 0.035, 'ground_length': 0.050}, False)
        tally_refusal(results[0], ['slider_offset'])
        assert [r.successful for r in results] == [False, True], [r.reason for r in results]
        assert 'slider_offset' in results[0].reason
        second = Geometry(0.050, 0.010, 0.018)
        assert geometry_in_force(listener, node_name) == second
        count = len(listener.received(topic))
        listener.wait_for_messages(topic, count + 20)
        messages = listener.received(topic)
        check_all_received(listener, namespace, geometries=(DEFAULT, first, second))
    assert_no_gap(messages, 100.0)
    assert_matches_kinematics(stamped_between(messages, answered, before), first)
    assert_matches_kinematics(stamped_between(messages, answered_2, time.time_ns()), second)


def test_publish_rate_change_retimes_the_running_timer(domain):
    namespace = f'/rate{domain}'
    node_name = f'{namespace}/iscm_node'
    topic = f'{namespace}/joint_states'
    with Listener(domain) as listener, NodeProcess(domain, namespace=namespace):
        subscribe_all(listener, namespace)
        listener.wait_for_messages(topic, 20)
        listener.wait_for(lambda: False, 1.5)
        (result,), before, answered = timed_set(listener, node_name,
                                                {'publish_rate': 250.0}, False)
        assert result.successful, result.reason
        listener.wait_for(lambda: False, 1.7)
        messages = listener.received(topic)
        check_all_received(listener, namespace)
    old = stamped_between(messages, before - 1_200_000_000, before)
    new = stamped_between(messages, answered + 200_000_000, answered + 1_400_000_000)
    # The rates over 1.2 s windows: a timer still at 100 Hz cannot publish faster than
    # that, whatever the host; a loaded host only makes a timer skip ticks (slower), so
    # the new rate is proven by exceeding the old one by a margin, and bounded above by
    # the new period.  The exact period is proven on a stepped /clock (the next test).
    assert 50.0 < window_rate(old) <= 105.0, window_rate(old)
    assert 125.0 < window_rate(new) <= 262.5, window_rate(new)
    # No gap at the change: test_sim_publish_rate_change_retimes_without_a_gap proves it on
    # a stepped clock (a wall-clock gap bound here measured the host's scheduling, not us).
    assert all(stamp_ns(b) > stamp_ns(a) for a, b in zip(messages, messages[1:]))
    assert_matches_kinematics(messages)


def test_sim_publish_rate_change_retimes_without_a_gap(domain):
    """On a stepped /clock, every period of the new rate yields exactly one sample."""
    namespace = f'/simrate{domain}'
    node_name = f'{namespace}/iscm_node'
    topic = f'{namespace}/joint_states'
    old_period, new_period = 10_000_000, 4_000_000  # 100 Hz, then 250 Hz
    with Listener(domain) as listener, NodeProcess(
            domain, namespace=namespace, parameters={'use_sim_time': True}) as node:
        listener.subscribe(topic, JointState)
        clock = SimClock(listener, topic)
        now = 2000 * 1_000_000_000
        clock.start(now)
        sent = [now]
        for _ in range(10):
            now += old_period
            sent.append(now)
            assert clock.step(now)
        (result,) = set_parameters(listener, node_name, {'publish_rate': 250.0})
        assert result.successful, result.reason
        # 4 ms steps: a timer still at 10 ms would skip one step in two or three.
        for _ in range(25):
            now += new_period
            sent.append(now)
            assert clock.step(now), f'no sample at the new period, {(now - sent[11]) * 1e-6} ms'
        listener.wait_for(lambda: False, 0.2)
        messages = listener.received(topic)
        status, _ = node.stop()
    check_valid(messages)
    assert status == 0
    assert [stamp_ns(m) for m in messages] == sent  # one sample per period, none extra
    assert_matches_kinematics(messages)


# --- clock ------------------------------------------------------------------------------
class SimClock:
    """Publishes /clock from the listener and waits for the node's JointState of each time."""

    def __init__(self, listener: Listener, topic: str) -> None:
        self.listener = listener
        self.topic = topic
        self.publisher = listener.node.create_publisher(Clock, '/clock', QoSProfile(depth=10))

    def publish(self, time_ns: int) -> None:
        sec, nanosec = divmod(time_ns, 1_000_000_000)
        self.publisher.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def stamps(self) -> list[int]:
        return [stamp_ns(m) for m in self.listener.received(self.topic)]

    def step(self, time_ns: int, timeout: float = 10.0, resend: float = 0.5) -> bool:
        """
        Publish ``time_ns``; True once a JointState stamped ``time_ns`` arrived.

        rclpy's /clock subscription is best effort with depth 1 (rclpy.time_source): a
        loaded host may drop one update.  So the same time is published again every
        ``resend`` seconds until its sample arrives; a repeated time does not move the
        node's clock, and the tests' ``stamps == sent`` would catch a second sample.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.publish(time_ns)
            resend_at = min(deadline, time.monotonic() + resend)
            while time.monotonic() < resend_at:
                with self.listener.lock:
                    recent = self.listener.messages[self.topic][-3:]
                if any(stamp_ns(m) == time_ns for _, m in recent):
                    return True
                time.sleep(0.0005)
        return False

    def start(self, time_ns: int, timeout: float = 60.0) -> None:
        """
        Publish ``time_ns`` until the node (once discovered) publishes its first sample.

        The timeout covers the node's start-up too: a fresh CI run beside a busy core, at
        the moment the signal sweep starts its process pool, took more than 15 s.
        """
        deadline = time.monotonic() + timeout
        while not self.step(time_ns, timeout=0.2):
            assert time.monotonic() < deadline, 'the node never followed /clock'


def assert_consistent(joint_states, geometry=DEFAULT, tolerance=1e-9) -> None:
    """Assert every JointState equals the closed form at its published angle to ``tolerance``."""
    for message in joint_states:
        expected = solve_state(geometry, message.position[0], message.velocity[0], 0.0)
        published = rebuilt_state(message)
        for field in ('slider_angle', 'coupler_length', 'slider_angular_velocity',
                      'coupler_velocity'):
            assert getattr(published, field) == pytest.approx(
                getattr(expected, field), rel=1e-9, abs=tolerance), (field, message)


@pytest.mark.parametrize('omega', [OMEGA, MAX_CRANK_VELOCITY], ids=['15rad_s', 'max_velocity'])
def test_sim_time_one_simulated_hour_is_the_closed_form(domain, omega):
    """Drive /clock through more than a simulated hour; every sample is the closed form."""
    namespace = f'/hour{domain}'
    topic = f'{namespace}/joint_states'
    theta0 = 0.5
    with Listener(domain) as listener, NodeProcess(
            domain, namespace=namespace,
            parameters={'use_sim_time': True, 'initial_crank_angle': theta0,
                        'crank_velocity': omega}) as node:
        listener.subscribe(topic, JointState)
        clock = SimClock(listener, topic)
        t0 = 1000 * 1_000_000_000
        clock.start(t0)
        rng = random.Random(domain)
        sent, missed, now = [t0], [], t0
        while now - t0 <= 3600 * 1_000_000_000 and len(missed) < 3:
            now += rng.randint(2_000_000_000, 10_000_000_000)  # 2-10 s, any ns
            sent.append(now)
            if not clock.step(now):
                missed.append(now)
        listener.wait_for(lambda: False, 0.3)
        messages = listener.received(topic)
        status, _ = node.stop()
    check_valid(messages)
    assert status == 0
    stamps = [stamp_ns(m) for m in messages]
    exact_worst = 0.0
    for message in messages:
        elapsed_ns = stamp_ns(message) - t0
        # The closed form in exact arithmetic (only pi rounded, to 50 digits).  A float
        # evaluation of it is no reference: at 10^4 rad/s after an hour its ulp is 7e-9 rad.
        exact = Fraction(theta0) + Fraction(omega) * Fraction(elapsed_ns, 1_000_000_000)
        exact -= 2 * PI * round(exact / (2 * PI))
        exact_worst = max(exact_worst, abs(float(Fraction(message.position[0]) - exact)))
    assert not missed, (
        f'no JointState for {len(missed)} clock updates from t - t0 = '
        f'{(missed[0] - t0) * 1e-9:.0f} s on (node stderr: {node.stderr[-600:]})')
    assert stamps == sent  # exactly one sample per clock update, stamped with it
    assert stamps[-1] - stamps[0] > 3600 * 1_000_000_000
    assert exact_worst <= 1e-9, f'crank angle off the exact closed form by {exact_worst:.3g}'
    # The node solves at the wrapped angle it publishes: the fields agree to rounding.
    assert_consistent(messages, tolerance=1e-12)


def test_sim_clock_jumps_back_and_forward(domain):
    namespace = f'/jump{domain}'
    topic = f'{namespace}/joint_states'
    second = 1_000_000_000
    step = 20_000_000  # 2 periods of the 100 Hz timer
    with Listener(domain) as listener, NodeProcess(
            domain, namespace=namespace, parameters={'use_sim_time': True}) as node:
        listener.subscribe(topic, JointState)
        clock = SimClock(listener, topic)
        now = 5000 * second
        clock.start(now)
        for _ in range(20):
            now += step
            assert clock.step(now)
        before_jump = len(listener.received(topic))
        # Backwards to t = 100 s: the node re-anchors, the crank continues from where it was.
        now = 100 * second
        clock.step(now, timeout=0.3)  # the timer may wait one period after a backward jump
        for _ in range(20):
            now += step
            assert clock.step(now)
        # Far forward (+1 h): one sample for the new time, no catch-up burst.
        count = len(listener.received(topic))
        jumped_from, now = now, now + 3600 * second
        jumped_to = now
        clock.publish(now)
        assert listener.wait_for(
            lambda: any(jumped_from < s <= jumped_to for s in clock.stamps()[count:]))
        for _ in range(5):
            now += step
            assert clock.step(now)
        # Counted once later samples arrived: a late catch-up sample would be in by now.
        burst = [s for s in clock.stamps()[count:] if jumped_from < s <= jumped_to]
        messages = listener.received(topic)
        status, _ = node.stop()
    check_valid(messages)
    assert status == 0
    output = node.stderr + node.stdout
    assert not any(mark in output for mark in EXCEPTION_MARKS), output
    jump_warnings = [line for line in output.splitlines() if 'clock jumped back' in line]
    assert len(jump_warnings) == 1 and 'WARN' in jump_warnings[0], output
    assert 1 <= len(burst) <= 2, f'{len(burst)} messages for one forward clock jump'

    pre, post = messages[:before_jump], messages[before_jump:]
    assert stamp_ns(post[0]) < stamp_ns(pre[-1])
    for part in (pre, post):  # each a closed form from its anchor, across the forward jump
        first = part[0]
        for message in part:
            expected = first.position[0] + OMEGA * (stamp_ns(message) - stamp_ns(first)) * 1e-9
            assert abs(angle_difference(message.position[0], expected)) <= 1e-9
    # Re-anchoring carries the last angle over the backward jump.
    assert abs(angle_difference(post[0].position[0], pre[-1].position[0])) <= 1e-9
    assert_matches_kinematics(messages)


def test_without_clock_nothing_is_published(domain):
    namespace = f'/noclock{domain}'
    topic = f'{namespace}/joint_states'
    with Listener(domain) as listener, NodeProcess(
            domain, namespace=namespace, parameters={'use_sim_time': True}) as node:
        listener.subscribe(topic, JointState)
        assert not listener.wait_for(lambda: listener.received(topic), 3.0)
        status, _ = node.stop()
    assert status == 0
    output = node.stderr + node.stdout
    waiting = [line for line in output.splitlines() if 'waiting for /clock' in line]
    assert len(waiting) == 1 and 'INFO' in waiting[0], output
    assert not error_lines(output), output


# --- shutdown ---------------------------------------------------------------------------
SHUTDOWN_CASES = [
    # (case, node parameters, runs)
    ('default', {}, 1),
    ('events', {'executor': 'events'}, 1),
    ('single_threaded', {'executor': 'single_threaded'}, 1),
    # At 5000 Hz a signal usually lands inside a tick: repeat to expose races.
    ('5000Hz', {'publish_rate': 5000.0}, 3),
    ('5000Hz_single_threaded', {'publish_rate': 5000.0, 'executor': 'single_threaded'}, 3),
    ('set_in_flight', {}, 1),
]


def fire_set_parameters(listener: Listener, node_name: str, values: dict):
    """Send a set_parameters request without waiting for the answer."""
    client = listener.node.create_client(SetParameters, f'{node_name}/set_parameters')
    assert client.wait_for_service(timeout_sec=10.0)
    request = SetParameters.Request(parameters=[
        Parameter(name, value=value).to_parameter_msg() for name, value in values.items()])
    return client, client.call_async(request)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('case, parameters, runs', SHUTDOWN_CASES,
                         ids=[case for case, _, _ in SHUTDOWN_CASES])
def test_signal_ends_the_node_cleanly_and_promptly(sig, case, parameters, runs):
    problems = []
    for run in range(runs):
        domain = random_domain_id()
        namespace = f'/stop{domain}'
        topic = f'{namespace}/joint_states'
        with Listener(domain) as listener, NodeProcess(domain, namespace=namespace,
                                                       parameters=parameters) as node:
            listener.subscribe(topic, JointState)
            assert listener.wait_for_messages(topic, 10)
            client = None
            if case == 'set_in_flight':
                client, _ = fire_set_parameters(
                    listener, f'{namespace}/iscm_node',
                    {'ground_length': 0.040, 'crank_velocity': 3.0})
            else:
                listener.wait_for(lambda: False, 0.2 * (run + 1))
            status, seconds = node.stop(sig, timeout=5.0)
            if client is not None:
                listener.node.destroy_client(client)
            messages = listener.received(topic)
        SHUTDOWN_TIMES[f'{case} {sig.name}'].append(seconds)
        check_valid(messages, (DEFAULT, Geometry(ground_length=0.040)))
        output = node.stderr + node.stdout
        marks = [mark for mark in EXCEPTION_MARKS if mark in output]
        if status != 0 or seconds > STOP_DEADLINE or marks:
            problems.append(f'run {run}: status {status}, {seconds:.3f} s, {marks}:\n'
                            f'{output[-1500:]}')
    assert not problems, '\n'.join(problems)

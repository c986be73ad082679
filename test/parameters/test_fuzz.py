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
Hypothesis fuzz of the paths bad input takes: geometry, parameter files, the node's check.

(a) Any geometry (valid or not, any types) x any crank state the node can
    reach: a GeometryError/ConfigError, or a state that is finite, has a
    positive coupler and closes the loop -- never another exception, never NaN.
(b) Parameter files as YAML text (dumped from generated dictionaries, or raw
    and malformed) through params.load_parameter_file + params.build_config,
    the validation the node runs: ConfigError or a NodeConfig that solves.
(c) The node's pre-rcl check, iscm_ros.parameters.check_ros_arguments, on
    the same files and on odd argument lists: ConfigError or nothing.

ROS-free except the node-guard test of (a), which imports the node module (rclpy)
but starts nothing.
"""

import math
import os

from hypothesis import example, given, HealthCheck, settings, strategies as st
from iscm_ros.kinematics import (ASSEMBLY_BRANCHES, Geometry, GeometryError, loop_closure_residual,
                                 MAX_LENGTH, MIN_LENGTH, solve_state)
from iscm_ros.parameters import (build_config, check_ros_arguments, ConfigError,
                                 load_parameter_file, MAX_CRANK_ACCELERATION, MAX_CRANK_VELOCITY,
                                 NodeConfig, PARAMETERS, ROS_PARAMETERS, SPECS,
                                 unknown_parameter_warnings)
import pytest
import yaml

FUZZ = settings(max_examples=400, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
NAMES = [spec.name for spec in PARAMETERS]
GEOMETRY_NAMES = ('ground_length', 'crank_length', 'slider_offset', 'assembly_branch')


def assert_solves(geometry: Geometry, crank_angle: float, crank_velocity: float,
                  crank_acceleration: float) -> None:
    """
    Assert the state is finite, the coupler positive and the loop closed.

    The loop closes to 1e-9 of the larger of L1 and L2 (the node's own guard,
    :func:`iscm_ros.node.is_publishable`, allows 1e-9 (L1 + L2)), see
    :func:`test_crank_much_longer_than_ground_passes_the_node_guard`.
    """
    state = solve_state(geometry, crank_angle, crank_velocity, crank_acceleration)
    assert all(math.isfinite(value) for value in state), state
    assert state.coupler_length > 0.0, state
    residual = loop_closure_residual(geometry, state)
    scale = max(geometry.ground_length, geometry.crank_length)
    assert residual <= 1e-9 * scale, (geometry, state, residual)


# --- (a) the parameter space ------------------------------------------------------------
any_length = st.one_of(
    st.floats(),  # everything, nan and inf included
    st.floats(min_value=MIN_LENGTH / 10, max_value=MAX_LENGTH * 10),
    st.floats(min_value=0.001, max_value=1.0),
    st.integers(min_value=-10, max_value=2 * int(MAX_LENGTH)),
    st.sampled_from([0.0, -0.0, 5e-324, MIN_LENGTH, MAX_LENGTH, 0.03, 0.01, 0.005]),
    st.none(), st.booleans(), st.text(max_size=4), st.lists(st.floats(), max_size=2),
)
any_branch = st.one_of(st.sampled_from(ASSEMBLY_BRANCHES), st.text(max_size=8), st.none(),
                       st.integers(), st.booleans())
#: Crank states the node can reach: a wrapped or moderately unwrapped angle (the node
#: solves at the unwrapped angle, up to 1e6 rad = 18 h at 15 rad/s), bounded rates.
crank_angles = st.one_of(st.floats(min_value=-4 * math.pi, max_value=4 * math.pi),
                         st.floats(min_value=-1e6, max_value=1e6),
                         st.sampled_from([0.0, math.pi, -math.pi, math.pi / 2, 1e-300]))
crank_velocities = st.floats(min_value=-MAX_CRANK_VELOCITY, max_value=MAX_CRANK_VELOCITY)
crank_accelerations = st.floats(min_value=-MAX_CRANK_ACCELERATION,
                                max_value=MAX_CRANK_ACCELERATION)


@st.composite
def turning_geometries(draw):
    """Valid-looking lengths near the turning boundary and at extreme ratios."""
    ground = draw(st.floats(min_value=MIN_LENGTH, max_value=MAX_LENGTH))
    crank = draw(st.floats(min_value=MIN_LENGTH, max_value=MAX_LENGTH))
    fraction = draw(st.one_of(st.floats(min_value=0.0, max_value=1.0),
                              st.sampled_from([1.0 - 1e-16, 1.0 - 1e-12, 1.0 - 1e-6, 1e-9])))
    offset = fraction * abs(ground - crank)
    return ground, crank, offset, draw(st.sampled_from(ASSEMBLY_BRANCHES))


@FUZZ
@given(lengths=st.one_of(st.tuples(any_length, any_length, any_length, any_branch),
                         turning_geometries()),
       crank_angle=crank_angles, crank_velocity=crank_velocities,
       crank_acceleration=crank_accelerations)
@example(lengths=(1e-200, 1e-201, 1e-202, 'positive'), crank_angle=0.3,
         crank_velocity=15.0, crank_acceleration=0.0)
@example(lengths=(1e200, 1e199, 1e198, 'positive'), crank_angle=0.3,
         crank_velocity=15.0, crank_acceleration=0.0)
@example(lengths=(0.03, 0.01, 0.02 * (1 - 1e-16), 'negative'), crank_angle=0.0,
         crank_velocity=MAX_CRANK_VELOCITY, crank_acceleration=MAX_CRANK_ACCELERATION)
def test_any_geometry_is_refused_or_solves(lengths, crank_angle, crank_velocity,
                                           crank_acceleration):
    try:
        geometry = Geometry(*lengths)
    except GeometryError:
        return
    assert_solves(geometry, crank_angle, crank_velocity, crank_acceleration)


@pytest.mark.ros
@pytest.mark.parametrize('lengths', [(1e-9, 1.0, 0.4999999995), (1e-3, 1e5, 5e4),
                                     (1e-3, 1e4, 5e3), (0.03, 0.01, 0.005)])
def test_crank_much_longer_than_ground_passes_the_node_guard(lengths):
    """The node publishes a sample only if node.is_publishable accepts it: it must here."""
    from iscm_ros.node.iscm_node import is_publishable

    config = build_config(dict(zip(('ground_length', 'crank_length', 'slider_offset'),
                                   lengths)))
    for k in range(63):
        state = solve_state(config.geometry, 0.1 * k, 15.0)
        assert is_publishable(state, config), (config.geometry, state)


@FUZZ
@given(values=st.fixed_dictionaries({}, optional={
    'ground_length': any_length, 'crank_length': any_length, 'slider_offset': any_length,
    'assembly_branch': any_branch, 'crank_velocity': st.floats() | st.integers(),
    'crank_acceleration': st.floats() | st.integers()}),
    crank_angle=crank_angles)
def test_any_parameter_values_are_refused_or_solve(values, crank_angle):
    try:
        config = build_config(values)
    except ConfigError:
        return
    assert isinstance(config, NodeConfig)
    assert_solves(config.geometry, crank_angle, config.crank_velocity,
                  config.crank_acceleration)


# --- (b) parameter files as YAML text ---------------------------------------------------
scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.integers(-2**70, 2**70),
                    st.floats(), st.text(max_size=12))
json_like = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.text(max_size=6), inner, max_size=4)), max_leaves=12)
weird_keys = st.one_of(st.text(max_size=12), st.integers(), st.floats(allow_nan=False),
                       st.booleans(), st.sampled_from(['', ' ', '.', 'a.b', 'qos_overrides.x',
                                                       'crank_lenght', 'use_sim_time']))
#: Values of the right type most of the time, so the validation goes deep.
typed_values = {
    'ground_length': st.floats(min_value=0.0, max_value=0.1) | any_length,
    'crank_length': st.floats(min_value=0.0, max_value=0.1) | any_length,
    'slider_offset': st.floats(min_value=0.0, max_value=0.1) | any_length,
    'assembly_branch': st.sampled_from(ASSEMBLY_BRANCHES) | any_branch,
    'initial_crank_angle': st.floats() | scalars,
    'crank_velocity': crank_velocities | scalars,
    'crank_acceleration': crank_accelerations | scalars,
    'publish_rate': st.floats(min_value=-1.0, max_value=20000.0) | scalars,
    'joint_names': st.lists(st.text(max_size=4), max_size=4) | json_like,
    'frame_id': st.text(max_size=6) | scalars,
    'marker_rate': st.floats(-5.0, 20000.0) | scalars,
    'executor': st.sampled_from(['auto', 'events', 'single_threaded']) | scalars,
}
parameter_dicts = st.one_of(
    st.fixed_dictionaries({}, optional=typed_values),
    st.fixed_dictionaries({}, optional={name: json_like for name in NAMES}),
    st.dictionaries(st.sampled_from(NAMES + list(ROS_PARAMETERS)) | weird_keys, json_like,
                    max_size=6),
)
node_keys = st.sampled_from(['/**', 'iscm_node', '/iscm_node', '/**/iscm_node', '/*/iscm_node',
                             'other_node', '/ns/iscm_node', '**', '/**/*', '']) | weird_keys


@st.composite
def documents(draw):
    """Draw a parameter file as a Python object: mostly well formed, sometimes not."""
    sections = draw(st.lists(st.tuples(node_keys, parameter_dicts), min_size=1, max_size=3))
    document = {}
    for key, parameters in sections:
        shape = draw(st.sampled_from(['ok'] * 6 + ['flat', 'junk', 'extra', 'no_ros']))
        if shape == 'ok':
            document[key] = {'ros__parameters': parameters}
        elif shape == 'flat':
            document[key] = parameters
        elif shape == 'junk':
            document[key] = draw(json_like)
        elif shape == 'extra':
            document[key] = {'ros__parameters': parameters, draw(weird_keys): draw(json_like)}
        else:
            document[key] = {'ros__parameters': draw(json_like)}
    return draw(st.one_of(st.just(document), st.just(document), json_like))


@st.composite
def yaml_texts(draw):
    """Draw the text of a parameter file: dumped, dumped then mangled, or raw."""
    kind = draw(st.sampled_from(['dump', 'dump', 'dump', 'mangled', 'raw', 'bytes']))
    if kind == 'raw':
        return draw(st.one_of(st.text(max_size=60), st.sampled_from(MALFORMED)))
    if kind == 'bytes':
        return draw(st.binary(max_size=60))
    text = yaml.safe_dump(draw(documents()), default_flow_style=draw(st.booleans()),
                          allow_unicode=draw(st.booleans()), sort_keys=False)
    if kind == 'mangled':
        position = draw(st.integers(0, len(text)))
        junk = draw(st.sampled_from(JUNK) | st.text(max_size=3))
        text = text[:position] + junk + text[position + draw(st.integers(0, 3)):]
    return text


JUNK = ['[', ']', '{', '}', ':', '- ', '\t', '\n  ', '"', "'", '&a ', '*a',
        '!!python/object:os.system ', '%YAML 1.1\n', '---\n', '...\n', '#', '? ', '\x00',
        '\ufeff']
MALFORMED = [
    '', ' ', '\n', '---', '...', '~', 'null', '[]', '{}', '- a\n- b', 'a: b: c',
    '/**:\n  ros__parameters:\n    ground_length: [0.03\n',
    '/**:\n\tros__parameters:\n\t\tground_length: 0.03\n',
    '/**:\n  ros__parameters:\n    ground_length: 0.03\n---\n/**: 5\n',
    '/**:\n  ros__parameters: &p\n    crank_length: 0.01\nother:\n  ros__parameters: *p\n',
    '/**:\n  ros__parameters:\n    ground_length: !!float nan\n',
    '/**:\n  ros__parameters:\n    ground_length: !!binary aGVsbG8=\n',
    '/**:\n  ros__parameters:\n    publish_rate: !!python/name:os.system\n',
    '/**:\n  ros__parameters:\n    joint_names: [a, 1, c]\n',
    '/**:\n  ros__parameters:\n    joint_names:\n',
    '/**:\n  ros__parameters:\n    a: ' + '[' * 3000 + ']' * 3000 + '\n',
    '/**:\n  ros__parameters:\n    a: ' + '{b: ' * 3000 + '1' + '}' * 3000 + '\n',
    '/**:\n  ros__parameters:\n    ground_length: 1' + '0' * 5000 + '\n',
    '/**:\n  ros__parameters:\n    ground_length: 0x1F\n',
    '? [a, b]\n: 1\n', '{[1]: 2}', '/**: {ros__parameters: {? [x]: 1}}',
    '"\\ud800"', '/**:\n  ros__parameters:\n    frame_id: "\\ud800"\n',
]


@pytest.fixture(scope='module')
def fuzz_dir(tmp_path_factory):
    return tmp_path_factory.mktemp('fuzz_yaml')


def write_file(directory, text) -> str:
    path = os.path.join(str(directory), 'params.yaml')
    if isinstance(text, bytes):
        with open(path, 'wb') as stream:
            stream.write(text)
    else:
        with open(path, 'w', encoding='utf-8', errors='surrogatepass') as stream:
            stream.write(text)
    return path


def load_and_build(path: str) -> None:
    """Run the node's validation of a file: ConfigError, or a config that solves."""
    try:
        values = load_parameter_file(path)
    except ConfigError:
        return
    assert isinstance(values, dict)
    unknown_parameter_warnings(values)  # the node warns about these: must not raise
    try:
        config = build_config(values)
    except ConfigError:
        return
    assert isinstance(config, NodeConfig)
    for angle in (0.0, 1.0, math.pi, -2.0):
        assert_solves(config.geometry, angle, config.crank_velocity, config.crank_acceleration)


@FUZZ
@given(text=yaml_texts())
def test_yaml_parameter_files_are_refused_or_valid(fuzz_dir, text):
    load_and_build(write_file(fuzz_dir, text))


@pytest.mark.parametrize('text', MALFORMED, ids=range(len(MALFORMED)))
def test_malformed_yaml_is_refused_or_valid(fuzz_dir, text):
    load_and_build(write_file(fuzz_dir, text))


# --- (c) the node's own check -----------------------------------------------------------
@FUZZ
@given(text=yaml_texts(), layout=st.sampled_from(['plain', 'twice', 'after_p', 'in_node_args']))
def test_node_check_command_line_raises_only_config_error(fuzz_dir, text, layout):
    path = write_file(fuzz_dir, text)
    args = {
        'plain': ['--ros-args', '--params-file', path],
        'twice': ['--ros-args', '--params-file', path, '--params-file', path],
        'after_p': ['--ros-args', '-p', 'publish_rate:=100.0', '--params-file', path, '--'],
        'in_node_args': ['--params-file', path, '--ros-args', '--params-file', path],
    }[layout]
    try:
        check_ros_arguments(args, SPECS)
    except ConfigError:
        pass


@FUZZ
@given(args=st.lists(st.one_of(
    st.sampled_from(['--ros-args', '--', '--params-file', '-p', 'x:=1', '/nonexistent.yaml',
                     '', '.', '/', '\x00']),
    st.text(max_size=8)), max_size=8))
def test_node_check_command_line_odd_arguments(args):
    try:
        check_ros_arguments(args, SPECS)
    except ConfigError:
        pass

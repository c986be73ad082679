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

"""Tests of geometry validation and of iscm_node's parameters (iscm_ros.parameters)."""

import math
from pathlib import Path

from hypothesis import given, settings, strategies as st
from iscm_ros.interface import MAX_PUBLISH_RATE
from iscm_ros.kinematics import (Geometry, GeometryError, MAX_LENGTH, MIN_COUPLER_FRACTION,
                                 MIN_LENGTH, solve_state, validate_geometry)
from iscm_ros.kinematics.geometry import check_slider_offset
from iscm_ros.parameters import (build_config, check_ros_arguments, check_value, ConfigError,
                                 load_parameter_file, MAX_CRANK_ACCELERATION,
                                 MAX_CRANK_VELOCITY, NodeConfig, PARAMETERS, SPECS,
                                 unknown_parameter_warnings)
from iscm_ros.parameters.iscm_node import DriveConfig
import pytest

LENGTHS = ('ground_length', 'crank_length', 'slider_offset')
#: L1 and L2 must be > 0; L4 may be 0 (geometry.check_slider_offset).
POSITIVE_LENGTHS = ('ground_length', 'crank_length')
DOUBLES = tuple(spec.name for spec in PARAMETERS if type(spec.default) is float)
GOOD_LENGTHS = {'ground_length': 0.030, 'crank_length': 0.010, 'slider_offset': 0.005}
REPO_ROOT = Path(__file__).resolve().parents[2]


def config_error(values):
    with pytest.raises(ConfigError) as info:
        build_config(values)
    assert type(info.value) is ConfigError
    return str(info.value)


def geometry_error(**overrides):
    arguments = dict(GOOD_LENGTHS, assembly_branch='positive')
    arguments.update(overrides)
    with pytest.raises(GeometryError) as info:
        validate_geometry(**arguments)
    with pytest.raises(GeometryError):
        Geometry(**arguments)
    return str(info.value)


# --------------------------------------------------------------------------
# geometry.validate_geometry
# --------------------------------------------------------------------------

@pytest.mark.parametrize('name', POSITIVE_LENGTHS)
@pytest.mark.parametrize('value', [0.0, -0.0, -1e-3, -5.0, math.nan, math.inf, -math.inf])
def test_geometry_rejects_non_positive_or_non_finite(name, value):
    message = geometry_error(**{name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert 'finite and > 0' in message


@pytest.mark.parametrize('name', LENGTHS)
@pytest.mark.parametrize('value', [True, False, '0.03', None, [0.03]])
def test_geometry_rejects_non_numbers(name, value):
    message = geometry_error(**{name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert 'must be a number of metres' in message


def test_geometry_accepts_integers_and_the_defaults():
    validate_geometry(3, 1, 1)  # Python callers may pass ints; ROS typing is params' job
    assert Geometry() == Geometry(0.030, 0.010, 0.005, 'positive')


@pytest.mark.parametrize('ground, crank, offset', [
    (0.030, 0.010, 0.020),          # offset == |L1 - L2|: L3 = 0 at theta2 = 0
    (0.030, 0.010, 0.025),          # offset > |L1 - L2|
    (0.030, 0.030, 0.001),          # L1 == L2: A reaches C
    (0.010, 0.030, 0.025),          # long crank, offset > L2 - L1
])
def test_geometry_that_cannot_turn(ground, crank, offset):
    message = geometry_error(ground_length=ground, crank_length=crank, slider_offset=offset)
    for part in (f'slider_offset = {offset!r}', f'ground_length = {ground!r}',
                 f'crank_length = {crank!r}',
                 'slider_offset < |ground_length - crank_length|'):
        assert part in message


def test_geometry_just_inside_the_boundary_turns():
    gap = 0.030 - 0.010
    floor = MIN_COUPLER_FRACTION * 0.040
    inside = math.sqrt(gap * gap - (1.01 * floor) ** 2)
    geometry = Geometry(0.030, 0.010, inside)
    assert geometry.min_coupler_length >= floor
    state = solve_state(geometry, 0.0, 15.0, 1.0)
    assert all(math.isfinite(value) for value in state) and state.coupler_length > 0.0
    geometry_error(slider_offset=gap)


@pytest.mark.parametrize('lengths', [(0.030, 0.010, math.nextafter(0.030 - 0.010, 0.0)),
                                     (1.0, 3.0, 1.9999999999999998)])
def test_geometry_too_close_to_the_boundary(lengths):
    message = geometry_error(**dict(zip(('ground_length', 'crank_length', 'slider_offset'),
                                        lengths)))
    assert 'too close' in message and 'shortest coupler_length' in message


@pytest.mark.parametrize('branch', ['Positive', 'pos', '', None, 1, '+'])
def test_geometry_unknown_branch(branch):
    message = geometry_error(assembly_branch=branch)
    assert message.startswith(f'assembly_branch = {branch!r}')
    assert "'positive'" in message and "'negative'" in message


# --------------------------------------------------------------------------
# params.build_config / check_value
# --------------------------------------------------------------------------

def test_defaults_build():
    config = build_config({})
    assert isinstance(config, NodeConfig)
    assert config.geometry == Geometry()
    for spec in PARAMETERS:
        if spec.name in LENGTHS or spec.name == 'assembly_branch':
            assert getattr(config.geometry, spec.name) == spec.default
        elif spec.name == 'joint_names':
            assert config.joint_names == tuple(spec.default)
        elif spec.name.startswith('drive.'):
            assert getattr(config.drive, spec.name[len('drive.'):]) == spec.default
        else:
            assert getattr(config, spec.name) == spec.default
        check_value(spec.name, spec.default)


@pytest.mark.parametrize('name', DOUBLES)
@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf])
def test_double_not_finite(name, value):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert 'finite' in message


@pytest.mark.parametrize('name', POSITIVE_LENGTHS)
@pytest.mark.parametrize('value', [0.0, -0.0, -0.01])
def test_length_not_positive(name, value):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert '> 0' in message


@pytest.mark.parametrize('name', POSITIVE_LENGTHS)
@pytest.mark.parametrize('value', [1e-10, 5e-324, 2e6, 1.3407807929942597e+154, 1e308])
def test_length_outside_the_representable_range(name, value):
    """Beyond [MIN_LENGTH, MAX_LENGTH] the closed form under- or overflows."""
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r} m')
    assert f'[{MIN_LENGTH!r}, {MAX_LENGTH!r}]' in message
    with pytest.raises(ConfigError):
        check_value(name, value)


@pytest.mark.parametrize('value', [-0.01, -5e-324, 2e6, 1e308])
def test_slider_offset_follows_the_geometry_rule(value):
    """L4 may be 0 (issue 10): the parameter takes geometry's own check, not a copy."""
    message = config_error({'slider_offset': value})
    with pytest.raises(GeometryError) as info:
        check_slider_offset(value)
    assert message == str(info.value)
    assert build_config({'slider_offset': 0.0}).geometry.slider_offset == 0.0


@pytest.mark.parametrize('lengths', [(MAX_LENGTH, MAX_LENGTH / 3, MAX_LENGTH / 7),
                                     (3 * MIN_LENGTH, MIN_LENGTH, MIN_LENGTH),
                                     (MAX_LENGTH, MIN_LENGTH, MIN_LENGTH)])
def test_length_range_boundaries_solve(lengths):
    config = build_config(dict(zip(LENGTHS, lengths)))
    for angle in (0.0, 1.0, math.pi):
        state = solve_state(config.geometry, angle, MAX_CRANK_VELOCITY, MAX_CRANK_ACCELERATION)
        assert all(math.isfinite(value) for value in state)


@pytest.mark.parametrize('name', DOUBLES)
@pytest.mark.parametrize('value', [50, 0, -3, 10 ** 17, 10 ** 400])
def test_integer_for_a_double(name, value):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r} (integer)')
    assert f'write {value}.0' in message
    with pytest.raises(ConfigError, match=f'write {value}.0'):
        check_value(name, value)


def test_integer_for_a_double_paper_example():
    assert 'write 50.0' in config_error({'publish_rate': 50})


@pytest.mark.parametrize('name', DOUBLES)
@pytest.mark.parametrize('value', [True, False, '0.03', None, [0.03]])
def test_wrong_type_for_a_double(name, value):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert 'must be a double' in message


@pytest.mark.parametrize('value', [0.0, -0.0, -1.0, math.nan, math.inf, -math.inf,
                                   MAX_PUBLISH_RATE * (1 + 1e-15), 1e300])
def test_publish_rate_out_of_range(value):
    message = config_error({'publish_rate': value})
    assert message.startswith(f'publish_rate = {value!r}')
    with pytest.raises(ConfigError):
        check_value('publish_rate', value)


@pytest.mark.parametrize('value', [1e-9, 1.0, MAX_PUBLISH_RATE])
def test_publish_rate_in_range(value):
    assert build_config({'publish_rate': value}).publish_rate == value


@pytest.mark.parametrize('name, limit', [('crank_velocity', MAX_CRANK_VELOCITY),
                                         ('crank_acceleration', MAX_CRANK_ACCELERATION)])
def test_crank_rates_bounded(name, limit):
    for value in (limit, -limit, 0.0):
        assert getattr(build_config({name: value}), name) == value
    for value in (math.nextafter(limit, math.inf), -math.nextafter(limit, math.inf)):
        message = config_error({name: value})
        assert message.startswith(f'{name} = {value!r}')
        assert repr(limit) in message


def test_initial_crank_angle_any_finite():
    assert build_config({'initial_crank_angle': -1e6}).initial_crank_angle == -1e6


@pytest.mark.parametrize('value, part', [
    (-1.0, 'within [0.0, 10000.0]'), (10001.0, 'within [0.0, 10000.0]'),
    (10, 'write 10.0'), (True, 'must be a double'), ('10', 'must be a double'),
])
def test_marker_rate(value, part):
    message = config_error({'marker_rate': value})
    assert message.startswith(f'marker_rate = {value!r}')
    assert part in message


@pytest.mark.parametrize('publish_rate, marker_rate, divider', [
    (100.0, 10.0, 10), (1000.0, 10.0, 100), (100.0, 30.0, 3), (100.0, 500.0, 1),
    (100.0, 0.0, 0)])
def test_marker_rate_sets_the_tick_divider(publish_rate, marker_rate, divider):
    config = build_config({'publish_rate': publish_rate, 'marker_rate': marker_rate})
    assert config.marker_divider == divider


@pytest.mark.parametrize('value, part', [
    (['a', 'b'], 'exactly 3 joints'), (['a', 'b', 'c', 'd'], 'exactly 3 joints'),
    (['a', 'b\0', 'c'], 'NUL character'), (['a', '\ud800', 'c'], 'UTF-8'),
    ([], 'exactly 3 joints'), (['a', 'a', 'b'], 'distinct'), (['a', '', 'b'], 'not be empty'),
    (['a', '  ', 'b'], 'not be empty'), (['a', 'b', 3], 'list of strings'),
    ('crank_joint', 'list of strings'), (None, 'list of strings'),
])
def test_joint_names(value, part):
    message = config_error({'joint_names': value})
    assert message.startswith(f'joint_names = {value!r}')
    assert part in message


def test_joint_names_tuple_accepted():
    config = build_config({'joint_names': ('c', 's', 'l')})
    assert config.joint_names == ('c', 's', 'l')


@pytest.mark.parametrize('name, value, part', [
    ('executor', 'multi_threaded', "'events', 'single_threaded'"),
    ('executor', '', 'one of'), ('executor', 1, 'must be a string'),
    ('assembly_branch', 'up', "'positive', 'negative'"),
    ('assembly_branch', None, 'must be a string'),
    ('frame_id', '', 'not be empty'), ('frame_id', ' \t', 'not be empty'),
    ('frame_id', 0, 'must be a string'),
])
def test_string_parameters(name, value, part):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert part in message
    with pytest.raises(ConfigError):
        check_value(name, value)


def test_geometry_that_cannot_turn_via_build_config():
    message = config_error({'slider_offset': 0.025})
    for part in ('slider_offset = 0.025', 'ground_length = 0.03', 'crank_length = 0.01',
                 'slider_offset < |ground_length - crank_length|'):
        assert part in message


def test_first_invalid_value_reported_before_geometry():
    message = config_error({'slider_offset': 0.025, 'publish_rate': -1.0})
    assert message.startswith('publish_rate')


def test_unknown_and_ros_parameters_ignored_by_build_config():
    assert build_config({'crank_lenght': 'x', 'use_sim_time': True}) == build_config({})


def test_valid_non_default_config():
    config = build_config({'ground_length': 0.010, 'crank_length': 0.030,
                           'slider_offset': 0.005, 'assembly_branch': 'negative',
                           'executor': 'single_threaded', 'publish_rate': 50.0})
    assert config.geometry == Geometry(0.010, 0.030, 0.005, 'negative')
    assert config.executor == 'single_threaded'
    assert config.publish_rate == 50.0


# --------------------------------------------------------------------------
# drive.* (docs/drives.md)
# --------------------------------------------------------------------------

def test_the_default_drive_is_the_clock():
    drive = build_config({}).drive
    assert isinstance(drive, DriveConfig)
    assert (drive.mode, drive.role) == ('clock', None)
    assert build_config({}) == build_config({'drive.mode': 'clock'})


@pytest.mark.parametrize('joint_names, joint, role', [
    (None, 'crank_joint', 'crank'), (None, 'coupler_joint', 'coupler'),
    (['a', 'b', 'c'], 'a', 'crank'), (['a', 'b', 'c'], 'c', 'coupler')])
def test_joint_state_drive_role(joint_names, joint, role):
    values = {'drive.mode': 'joint_state', 'drive.joint': joint}
    if joint_names:
        values['joint_names'] = joint_names
    assert build_config(values).drive.role == role


@pytest.mark.parametrize('joint', ['slider_joint', 'crank', 'a'])
def test_joint_state_drive_on_no_crank_or_coupler_joint(joint):
    message = config_error({'drive.mode': 'joint_state', 'drive.joint': joint})
    assert message.startswith(f'drive.joint = {joint!r}')
    assert "'crank_joint'" in message and "'coupler_joint'" in message


def test_drive_joint_is_only_judged_in_joint_state_mode():
    """Renamed joints keep working on the clock, as before drive.* existed."""
    for mode in ('clock', 'oscillate'):
        config = build_config({'joint_names': ['a', 'b', 'c'], 'drive.mode': mode})
        assert config.drive.role is None and config.drive.joint == 'crank_joint'


@pytest.mark.parametrize('name, value, part', [
    ('drive.mode', 'sine', "'clock', 'oscillate', 'joint_state'"),
    ('drive.mode', 1, 'must be a string'),
    ('drive.crank_side', 'left', "'upper', 'lower'"),
    ('drive.joint', ' ', 'not be empty'),
    ('drive.timeout', 0.0, '> 0.0'), ('drive.timeout', 3600.5, '<= 3600.0'),
    ('drive.cutoff_frequency', -1.0, '> 0.0'), ('drive.max_rate', 0.0, '> 0.0'),
    ('drive.amplitude', -0.1, 'within [0.0, 1000.0]'),
    ('drive.frequency', 1000.5, 'within [0.0, 1000.0]'),
    ('drive.offset', math.nan, 'finite'), ('drive.timeout', 1, 'write 1.0'),
])
def test_drive_parameters_refused(name, value, part):
    message = config_error({name: value})
    assert message.startswith(f'{name} = {value!r}')
    assert part in message


def test_oscillate_drive_values_kept():
    drive = build_config({'drive.mode': 'oscillate', 'drive.offset': -0.5,
                          'drive.amplitude': 0.25, 'drive.frequency': 3.0}).drive
    assert (drive.mode, drive.offset, drive.amplitude, drive.frequency) == (
        'oscillate', -0.5, 0.25, 3.0)


def test_qos_overrides_are_not_ours_to_check():
    names = ['qos_overrides./joint_states.publisher.reliability',
             'qos_overrides./rig/drive_joint_states.subscription.depth']
    assert build_config(dict.fromkeys(names, 'x')) == build_config({})
    assert unknown_parameter_warnings(names) == []
    check_ros_arguments(['n', '--ros-args', '-p', f'{names[0]}:=best_effort'], SPECS)


# --------------------------------------------------------------------------
# unknown_parameter_warnings
# --------------------------------------------------------------------------

def test_unknown_parameter_warnings():
    warnings = unknown_parameter_warnings(
        ['crank_lenght', 'ground_length', 'use_sim_time', 'qos_overrides./x.publisher.depth',
         'zzzz'])
    assert len(warnings) == 2
    assert "'crank_lenght'" in warnings[0] and "did you mean 'crank_length'" in warnings[0]
    assert "'zzzz'" in warnings[1] and 'did you mean' not in warnings[1]
    assert unknown_parameter_warnings(list(SPECS)) == []
    assert unknown_parameter_warnings(['publish_rat'])[0].endswith("'publish_rate'?")


def test_unknown_parameter_warnings_non_string_keys():
    """A YAML file may have non-string keys; they are unknown names, not a crash."""
    assert len(unknown_parameter_warnings([1, None])) == 2


# --------------------------------------------------------------------------
# load_parameter_file
# --------------------------------------------------------------------------

def write(tmp_path, text, name='params.yaml'):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    return str(path)


def section(key, **values):
    body = ''.join(f'    {name}: {value}\n' for name, value in values.items())
    return f'{key}:\n  ros__parameters:\n{body}'


@pytest.mark.parametrize('key, namespace, matches', [
    ('iscm_node', '/', True),
    ('iscm_node', '/bar', False),       # a plain name is the root namespace only
    ('/iscm_node', '/', True),
    ('/iscm_node', '/bar', False),
    ('/**', '/', True),
    ('/**', '/a/b', True),
    ('/**/iscm_node', '/', True),
    ('/**/iscm_node', '/bar', True),
    ('/**/iscm_node', '/a/b', True),
    ('/ns/iscm_node', '/ns', True),
    ('/ns/iscm_node', '/ns/', True),
    ('/ns/iscm_node', '/', False),
    ('/ns/iscm_node', '/other', False),
    ('/ns/*', '/ns', True),
    ('/ns/*', '/ns/sub', False),        # '*' is one segment
    ('/*', '/', True),
    ('/*', '/ns', False),
    ('other_node', '/', False),
    ('/**/other_node', '/ns', False),
    ('/ns/iscm_node_2', '/ns', False),
    ('/bar/iscm_node', '/bar', True),
])
def test_node_key_matching(tmp_path, key, namespace, matches):
    path = write(tmp_path, section(key, publish_rate=42.0))
    values = load_parameter_file(path, namespace=namespace)
    assert values == ({'publish_rate': 42.0} if matches else {})


def test_precedence_later_overrides_earlier(tmp_path):
    text = (section('/**', publish_rate=1.0, frame_id='a')
            + section('iscm_node', publish_rate=2.0)
            + section('/**/iscm_node', crank_velocity=3.0))
    assert load_parameter_file(write(tmp_path, text)) == {
        'publish_rate': 2.0, 'frame_id': 'a', 'crank_velocity': 3.0}
    reverse = section('iscm_node', publish_rate=2.0) + section('/**', publish_rate=1.0)
    assert load_parameter_file(write(tmp_path, reverse)) == {'publish_rate': 1.0}


def test_non_default_node_name(tmp_path):
    path = write(tmp_path, section('/**/iscm_node', publish_rate=1.0)
                 + section('/robot/arm', publish_rate=2.0))
    assert load_parameter_file(path, node_name='arm', namespace='/robot') == {
        'publish_rate': 2.0}


def test_missing_file(tmp_path):
    path = str(tmp_path / 'missing.yaml')
    with pytest.raises(ConfigError, match='missing.yaml'):
        load_parameter_file(path)


@pytest.mark.parametrize('text', ['a: [1, 2\n', 'a: b: c\n', '\tkey: 1\n',
                                  'x: ' + '1' * 5000 + '\n'])
def test_invalid_yaml(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_parameter_file(path)
    assert type(info.value) is ConfigError
    assert 'not valid YAML' in str(info.value) and path in str(info.value)


@pytest.mark.parametrize('text', ['', '- iscm_node\n', '42\n', 'just a string\n'])
def test_non_mapping_document(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match='expected a mapping'):
        load_parameter_file(path)


@pytest.mark.parametrize('text', [
    'iscm_node:\n  parameters:\n    publish_rate: 1.0\n',
    'iscm_node: 3\n',
    'iscm_node:\n  ros__parameters: [1, 2]\n',
    '/**:\n  ros__parameters:\n',
])
def test_section_without_ros_parameters(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError, match="has no 'ros__parameters'"):
        load_parameter_file(path)


def test_non_matching_malformed_section_is_ignored(tmp_path):
    path = write(tmp_path, 'other_node: 3\n' + section('iscm_node', publish_rate=5.0))
    assert load_parameter_file(path) == {'publish_rate': 5.0}


def test_loaded_file_feeds_build_config(tmp_path):
    path = write(tmp_path, section('/**', publish_rate=50, crank_lenght=0.01))
    values = load_parameter_file(path)
    assert unknown_parameter_warnings(values) == [
        "unknown parameter 'crank_lenght' ignored; did you mean 'crank_length'?"]
    assert 'write 50.0' in config_error(values)


def test_shipped_parameter_file_is_valid():
    path = REPO_ROOT / 'config' / 'iscm.yaml'
    values = load_parameter_file(str(path))
    assert values
    assert unknown_parameter_warnings(values) == []
    build_config(values)
    build_config(load_parameter_file(str(path), namespace='/some/ns'))


# --------------------------------------------------------------------------
# Fuzz: build_config returns a usable NodeConfig or raises ConfigError
# --------------------------------------------------------------------------

any_value = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-0.1, 0.1),
    st.integers(),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(['positive', 'negative', 'events', 'single_threaded', 'base_link']),
    st.lists(st.one_of(st.text(max_size=6), st.integers(), st.floats()), max_size=4),
    st.lists(st.text(min_size=1, max_size=6), min_size=3, max_size=3),
    st.none(),
)
names = st.one_of(st.sampled_from(list(SPECS)), st.text(max_size=16),
                  st.sampled_from(['use_sim_time', 'crank_lenght', 'qos_overrides./a']))


@settings(max_examples=1500, deadline=None)
@given(st.dictionaries(names, any_value, max_size=8))
def test_build_config_fuzz(values):
    try:
        config = build_config(values)
    except ConfigError as error:
        message = str(error)
        assert any(message.startswith(f'{name} = ') for name in SPECS), message
        return
    assert isinstance(config, NodeConfig)
    geometry = config.geometry
    validate_geometry(geometry.ground_length, geometry.crank_length,
                      geometry.slider_offset, geometry.assembly_branch)
    for angle in (config.initial_crank_angle, 0.0, 1.0, math.pi, -2.0):
        state = solve_state(geometry, angle, config.crank_velocity, config.crank_acceleration)
        assert all(math.isfinite(value) for value in state)
    assert all(isinstance(name, str) for name in unknown_parameter_warnings(values))


@settings(max_examples=300, deadline=None)
@given(st.fixed_dictionaries({}, optional={
    'ground_length': st.floats(1e-4, 1.0), 'crank_length': st.floats(1e-4, 1.0),
    'slider_offset': st.floats(1e-5, 0.5),
    'assembly_branch': st.sampled_from(['positive', 'negative']),
    'crank_velocity': st.floats(-MAX_CRANK_VELOCITY, MAX_CRANK_VELOCITY),
    'crank_acceleration': st.floats(-MAX_CRANK_ACCELERATION, MAX_CRANK_ACCELERATION),
    'initial_crank_angle': st.floats(-1e6, 1e6)}))
def test_build_config_fuzz_plausible(values):
    """Mostly-valid sets: success exactly when the geometry turns fully."""
    merged = dict(GOOD_LENGTHS)
    merged.update({k: v for k, v in values.items() if k in GOOD_LENGTHS})
    ground, crank, offset = (merged[name] for name in ('ground_length', 'crank_length',
                                                       'slider_offset'))
    gap = abs(ground - crank)
    if not offset < gap:
        assert 'slider_offset < |ground_length - crank_length|' in config_error(values)
        return
    if not math.sqrt((gap - offset) * (gap + offset)) >= MIN_COUPLER_FRACTION * (ground + crank):
        # It turns, but its shortest coupler would be lost to rounding.
        assert 'is too close to |ground_length - crank_length|' in config_error(values)
        return
    config = build_config(values)
    state = solve_state(config.geometry, config.initial_crank_angle, config.crank_velocity,
                        config.crank_acceleration)
    assert all(math.isfinite(value) for value in state)


@pytest.mark.parametrize('text, expected', [
    ('1e3', 1000.0), ('1.0e3', 1000.0), ('-1.5e-3', -0.0015), ('50', 50), ('50.0', 50.0),
    ('.5', 0.5), ('.inf', math.inf), ('1_000', '1_000'), ('2024-01-01', '2024-01-01'),
    ('0x10', '0x10'), ('true', True), ('abc', 'abc')])
def test_yaml_scalars_follow_ros_2_rules(text, expected):
    from iscm_ros.parameters import parse_yaml
    value = parse_yaml(text)
    assert value == expected and type(value) is type(expected)


def test_exponent_floats_in_a_parameter_file_are_doubles(tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text('/**:\n  ros__parameters:\n    crank_acceleration: 1.0e3\n'
                    '    crank_velocity: 1e1\n')
    config = build_config(load_parameter_file(str(path)))
    assert (config.crank_acceleration, config.crank_velocity) == (1000.0, 10.0)


def test_command_line_is_checked_with_the_same_rules(tmp_path):
    check_ros_arguments(['iscm_node', '--ros-args', '-p', 'crank_velocity:=1e3'], SPECS)
    for bad in ('ground_length:=abc', 'publish_rate:=50', 'use_sim_time:=1',
                'joint_names:=[a,1,c]'):
        with pytest.raises(ConfigError) as info:
            check_ros_arguments(['iscm_node', '--ros-args', '-p', bad], SPECS)
        assert bad.split(':=')[0] in str(info.value)


def test_qos_overrides_in_a_parameter_file(tmp_path):
    """ROS 2 writes them nested: topic and entity are mapping levels, flattened by ROS."""
    path = write(tmp_path, '/**:\n  ros__parameters:\n    publish_rate: 50.0\n'
                 '    qos_overrides:\n      /joint_states:\n        publisher:\n'
                 '          reliability: best_effort\n          depth: 3\n')
    values = load_parameter_file(path)
    assert values == {'publish_rate': 50.0,
                      'qos_overrides./joint_states.publisher.reliability': 'best_effort',
                      'qos_overrides./joint_states.publisher.depth': 3}
    assert unknown_parameter_warnings(values) == []
    assert build_config(values) == build_config({'publish_rate': 50.0})


def test_docs_list_every_parameter():
    text = (REPO_ROOT / 'docs' / 'parameters.md').read_text(encoding='utf-8')
    section = text.split('\n## iscm_node', 1)[1].split('\n## ', 1)[0]
    for spec in PARAMETERS:
        assert f'| `{spec.name}` | ' in section, spec.name
    assert '| `qos_overrides.' in section

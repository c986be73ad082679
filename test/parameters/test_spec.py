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

"""Tests of the parameter machinery (spec, ROS-YAML form, --ros-args) on any table."""

import math

from iscm_ros.interface import EXECUTOR_CHOICES, MAX_PUBLISH_RATE
from iscm_ros.kinematics.geometry import (ASSEMBLY_BRANCHES, MAX_LENGTH, MIN_LENGTH,
                                          MIN_SLIDER_OFFSET)
from iscm_ros.parameters import (check_parameter_file, check_ros_arguments, check_values,
                                 ConfigError, load_parameter_file, PARAMETERS, ParameterSpec,
                                 SPECS)
from iscm_ros.parameters.node_wide import EXECUTOR, resolve_executor
import pytest


def check_point(name, value):
    if len(value) != 2:
        raise ValueError(f'{name} = {value!r}: need [y, z]')


#: A table shaped like macpherson_node's (issue 10): nested names, [y, z] double arrays.
POINT = ParameterSpec('hardpoints.lower_arm_inboard', [0.35, 0.15], 'O: inner pivot [y, z]',
                      unit='m', validator=check_point)
BUMP = ParameterSpec('travel.bump', 0.08, 'bump travel limit', unit='m', minimum=0.0,
                     maximum=0.5, exclusive_minimum=True)
OTHER = {spec.name: spec for spec in (POINT, BUMP)}


def refused(specs, values) -> str:
    with pytest.raises(ConfigError) as info:
        check_values(specs, values)
    assert type(info.value) is ConfigError
    return str(info.value)


@pytest.mark.parametrize('spec', [s for s in PARAMETERS if s.maximum is not None],
                         ids=lambda s: s.name)
def test_range_in_the_description_is_the_range_enforced(spec):
    assert spec.limits() in spec.description
    assert repr(spec.minimum) in spec.description and repr(spec.maximum) in spec.description
    check_values(SPECS, {spec.name: spec.maximum})
    beyond = math.nextafter(spec.maximum, math.inf)
    message = refused(SPECS, {spec.name: beyond})
    assert message.startswith(f'{spec.name} = {beyond!r}') and spec.limits() in message
    below = spec.minimum if spec.exclusive_minimum else math.nextafter(spec.minimum, -math.inf)
    assert spec.limits() in refused(SPECS, {spec.name: below})


def test_generated_descriptions_carry_the_source_numbers():
    for name in ('ground_length', 'crank_length'):
        assert f'[{MIN_LENGTH!r}, {MAX_LENGTH!r}] m' in SPECS[name].description
    assert f'[{MIN_SLIDER_OFFSET!r}, {MAX_LENGTH!r}] m' in SPECS['slider_offset'].description
    assert repr(MAX_PUBLISH_RATE) in SPECS['publish_rate'].description
    assert SPECS['publish_rate'].description.endswith('> 0.0 and <= 10000.0 Hz')
    assert '1e-9' not in ''.join(spec.description for spec in PARAMETERS)  # no stale prose


@pytest.mark.parametrize('name, choices', [('assembly_branch', ASSEMBLY_BRANCHES),
                                           ('executor', EXECUTOR_CHOICES)])
def test_choices_come_from_their_source(name, choices):
    spec = SPECS[name]
    assert spec.choices == choices
    for choice in choices:
        check_values(SPECS, {name: choice})
    message = refused(SPECS, {name: 'nope'})
    assert message == f"{name} = 'nope': must be one of " + ', '.join(map(repr, choices))
    assert message.split(': ', 1)[1].replace('must be ', '') in spec.description


def test_validator_of_the_lengths_is_the_geometry_s():
    assert SPECS['ground_length'].validator.__module__ == 'iscm_ros.kinematics.geometry'
    check_values(SPECS, {'slider_offset': MIN_SLIDER_OFFSET})
    assert 'ground_length = 0.0 m' in refused(SPECS, {'ground_length': 0.0})


def test_nested_names_and_double_arrays():
    assert check_values(OTHER, {}) == {'hardpoints.lower_arm_inboard': [0.35, 0.15],
                                       'travel.bump': 0.08}
    assert POINT.expected() == 'a list of doubles'
    assert refused(OTHER, {POINT.name: [0.3, 1]}) == (
        'hardpoints.lower_arm_inboard = [0.3, 1] (integers): must be a list of doubles, '
        'write [0.3, 1.0]')
    assert 'must be a list of doubles' in refused(OTHER, {POINT.name: [0.3, 'a']})
    assert 'need [y, z]' in refused(OTHER, {POINT.name: [0.3, 0.1, 0.0]})
    assert '> 0.0 and <= 0.5 m' in refused(OTHER, {'travel.bump': 0.0})
    assert POINT.description == 'O: inner pivot [y, z] [m]'


def test_nested_yaml_mappings_become_dotted_names(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('/**:\n  ros__parameters:\n    hardpoints:\n'
                    '      lower_arm_inboard: [0.3, 0.1]\n    travel: {bump: 0.07}\n')
    check_parameter_file(str(path))
    values = load_parameter_file(str(path), node_name='macpherson_node')
    assert values == {'hardpoints.lower_arm_inboard': [0.3, 0.1], 'travel.bump': 0.07}
    assert check_values(OTHER, values)['travel.bump'] == 0.07


@pytest.mark.parametrize('text, part', [
    ('', 'expected a mapping'),
    ('/**:\n  ros__parameters:\n    a: [1, 2.0]\n', 'a = [1, 2.0]: an array must hold'),
    ('/**:\n  ros__parameters:\n    a: [[1]]\n', 'a = [[1]]: an array cannot hold arrays'),
    ('other_node: 3\n', "section 'other_node' has no 'ros__parameters'"),
    ('iscm_node:\n  ground_length: 0.03\n', "section 'iscm_node' has no 'ros__parameters'"),
    ('/**:\n  ros__parameters:\n', "section '/**' has no 'ros__parameters'"),
])
def test_parameter_file_form_as_rcl_reads_it(tmp_path, text, part):
    """Files rcl refuses (with no reason) or misreads, for any node: one clear line."""
    path = tmp_path / 'p.yaml'
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        check_parameter_file(str(path))
    assert part in str(info.value) and str(path) in str(info.value)


def test_parameter_file_form_accepts_namespaces_and_any_values(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('ns:\n  iscm_node:\n    ros__parameters:\n      publish_rate: 7.0\n'
                    '/**:\n  ros__parameters:\n    empty: []\n    other: abc\n')
    check_parameter_file(str(path))


@pytest.mark.parametrize('argument, part', [
    ('ground_length:=abc', "ground_length = 'abc' (string): must be a double"),
    ('publish_rate:=50', 'write 50.0'),
    ('use_sim_time:=1', 'use_sim_time = 1 (integer): must be a bool'),
    ('anything:=[1, 2.0]', 'an array must hold'),
    ('frame_id:=[a', 'not valid YAML'),
])
def test_ros_arguments_rcl_would_drop_or_refuse_vaguely(argument, part):
    with pytest.raises(ConfigError) as info:
        check_ros_arguments(['n', '--ros-args', '-p', argument], SPECS)
    assert part in str(info.value)


def test_ros_arguments_leave_the_rules_to_the_node():
    """Type-correct values go on to rcl and the node, which applies the rules once."""
    check_ros_arguments(['n', '--ros-args', '-p', 'publish_rate:=-1.0', '-p', 'x:=abc',
                         '-p', 'other_node:publish_rate:=abc', '--', '-p', 'a:=[1, 2.0]'],
                        SPECS)


@pytest.mark.parametrize('requested, has_inputs, runs', [
    ('auto', True, 'single_threaded'), ('auto', False, 'events'),
    ('events', True, 'events'), ('events', False, 'events'),
    ('single_threaded', True, 'single_threaded'), ('single_threaded', False, 'single_threaded'),
])
def test_auto_executor_is_single_threaded_exactly_for_a_node_with_inputs(requested, has_inputs,
                                                                         runs):
    assert EXECUTOR.default == 'auto'
    assert resolve_executor(requested, has_inputs) == runs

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
Refusals of the corner: one line naming the hardpoint or parameter, nothing else raised.

The values are checked by the specs macpherson_node declares, so a file read by a tool
is refused in the node's words.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
from iscm_ros.parameters import load_parameter_file
from iscm_ros.parameters.corner import (build_corner_config, flatten_parameters, load_corner_file,
                                        unknown_corner_parameters)
from iscm_ros.suspension import HARDPOINT_NAMES, STATE_FIELDS, SuspensionError
import numpy as np
from pose_solver import CONFIG
import pytest

VALUES = flatten_parameters(load_parameter_file(CONFIG, node_name='macpherson_node'))


def refusal(**changes):
    values = dict(VALUES)
    values.update({name.replace('__', '.'): value for name, value in changes.items()})
    with pytest.raises(SuspensionError) as info:
        build_corner_config(values)
    message = str(info.value)
    assert '\n' not in message
    return message


def point(name):
    return list(VALUES[f'hardpoints.{name}'])


def test_the_shipped_file_reads_nested_and_dotted_alike():
    config, warnings = load_corner_file(CONFIG)
    assert warnings == []
    dotted = build_corner_config(VALUES)
    assert dotted.corner.state(0.0) == config.corner.state(0.0)
    assert config.drive.amplitude == 0.05 and config.drive.frequency == 1.5
    assert config.drive.wheel_travel(1.0 / 6.0) == pytest.approx(0.05)


@pytest.mark.parametrize('first, second, reason', [
    ('lower_ball_joint', 'lower_arm_inboard', 'zero length'),
    ('strut_top', 'lower_arm_inboard', 'zero length'),
    ('strut_bottom', 'strut_top', 'strut axis has zero length'),
    ('lower_ball_joint', 'strut_top', 'top mount'),
    ('contact_patch', 'wheel_center', 'wheel plane'),
])
def test_coincident_points(first, second, reason):
    message = refusal(**{f'hardpoints__{first}': point(second)})
    assert message.startswith(f'hardpoints.{first} = ') and f'hardpoints.{second}' in message
    assert reason in message


@pytest.mark.parametrize('name', HARDPOINT_NAMES)
def test_a_hardpoint_across_the_centreline(name):
    y, z = point(name)
    message = refusal(**{f'hardpoints__{name}': [-y, z]})
    # a moved contact_patch flips the side, so the first other hardpoint is named
    named = 'lower_arm_inboard' if name == 'contact_patch' else name
    assert message.startswith(f'hardpoints.{named} = ') and 'centreline' in message


@pytest.mark.parametrize('name', HARDPOINT_NAMES)
@pytest.mark.parametrize('value, reason', [
    ([0, 0.2], 'write [0.0, 0.2]'), ([0.5], 'two doubles'),
    ('0.5, 0.2', 'must be a list of doubles'), ([math.nan, 0.2], 'finite'),
    ([0.5, math.inf], 'finite'), ([2e3, 0.2], 'within'), (None, 'must be a list of doubles')])
def test_malformed_hardpoints(name, value, reason):
    message = refusal(**{f'hardpoints__{name}': value})
    assert message.startswith(f'hardpoints.{name} = ') and reason in message


@pytest.mark.parametrize('name', ['hardpoints.strut_top', 'travel.bump', 'travel.rebound'])
def test_missing_parameters(name):
    values = {key: value for key, value in VALUES.items() if key != name}
    with pytest.raises(SuspensionError, match=f'^{name}: missing'):
        build_corner_config(values)


def test_layouts_the_sign_conventions_cannot_describe():
    assert refusal(hardpoints__lower_ball_joint=[0.2, 0.165]).startswith(
        'hardpoints.lower_ball_joint')  # inboard of O
    assert refusal(hardpoints__wheel_center=[0.74, -0.3]).startswith('hardpoints.wheel_center')
    assert refusal(hardpoints__strut_top=[0.53, 0.1]).startswith('hardpoints.strut_top')
    assert refusal(hardpoints__strut_bottom=[0.49, 1.2]).startswith('hardpoints.strut_bottom')


@pytest.mark.parametrize('name, value, reason', [
    ('travel.bump', 0.0, '> 0'), ('travel.rebound', -0.05, '> 0'),
    ('travel.bump', 1, 'write 1.0'), ('travel.bump', math.nan, 'finite'),
    ('travel.bump', 0.6, 'reaches at most'), ('travel.rebound', 0.6, 'reaches at most'),
    ('drive.amplitude', 0.09, 'outside the travel range'),
    ('drive.offset', -0.05, 'outside the travel range'),
    ('drive.amplitude', -0.01, 'within [0.0, '), ('drive.frequency', -1.0, 'within'),
    ('drive.frequency', '1.0', 'must be a double')])
def test_travel_and_drive(name, value, reason):
    message = refusal(**{name.replace('.', '__'): value})
    assert f'{name} = ' in message.split(': ')[0] and reason in message


def test_a_travel_range_that_leaves_the_assembly_names_the_limit_and_why():
    message = refusal(travel__bump=0.6)
    assert message.startswith('travel.bump = 0.6 m: the corner reaches at most ')
    assert 'before' in message


def test_unknown_names_are_warned_with_a_hint():
    values = dict(VALUES, **{'hardpoints.strut_tpo': [0.5, 0.8], 'publish_rate': 100.0})
    assert unknown_corner_parameters(values) == [
        "unknown parameter 'hardpoints.strut_tpo' ignored; did you mean 'hardpoints.strut_top'?"]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.floats(-1.2, 1.2), st.floats(-0.5, 1.5)), min_size=6,
                max_size=6), st.floats(0.001, 0.5), st.floats(0.001, 0.5))
def test_any_hardpoints_are_refused_or_give_finite_outputs(points, bump, rebound):
    """Random layouts: a SuspensionError, or a corner whose whole range is finite."""
    values = dict(VALUES, **{'travel.bump': bump, 'travel.rebound': rebound,
                             'drive.amplitude': 0.0})
    values.update({f'hardpoints.{name}': list(p) for name, p in zip(HARDPOINT_NAMES, points)})
    try:
        corner = build_corner_config(values).corner
    except SuspensionError as error:
        assert '\n' not in str(error)
        return
    states = corner.states_at_wheel_travel(np.linspace(-rebound, bump, 33))
    for name in STATE_FIELDS:
        assert np.all(np.isfinite(states[name])), name
    assert np.all(states['motion_ratio'] > 0.0)
    assert np.all(np.diff(states['strut_length']) < 0.0)

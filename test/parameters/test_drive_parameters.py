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

"""Tests of the drive.* parameter table: defaults valid, docstring table = specs, names shared."""

from pathlib import Path
import re

from iscm_ros.interface import DEFAULT_JOINT_NAMES
from iscm_ros.kinematics import CRANK_SIDES
from iscm_ros.parameters import ConfigError
from iscm_ros.parameters import corner as corner_parameters
from iscm_ros.parameters import drive as drive_parameter_module
from iscm_ros.parameters.drive import (drive_joint_role, DRIVE_MODES, drive_parameters,
                                       ISCM_DRIVE_PARAMETERS)
import pytest

SPECS = {spec.name: spec for spec in ISCM_DRIVE_PARAMETERS}


def documented_rows():
    """(name, type, read-only) of each row of the module docstring's table."""
    rows = re.findall(r'^``(drive\.\w+)``\s+(\w+)\s+.*\s(yes|no)$',
                      drive_parameter_module.__doc__, re.MULTILINE)
    return {name: (kind, flag == 'yes') for name, kind, flag in rows}


def test_every_name_is_under_drive_and_every_default_is_valid():
    assert len(SPECS) == len(ISCM_DRIVE_PARAMETERS)
    for spec in ISCM_DRIVE_PARAMETERS:
        assert spec.name.startswith('drive.')
        spec.check(spec.default)


def test_the_docstring_table_is_the_table():
    types = {str: 'string', float: 'double'}
    assert documented_rows() == {spec.name: (types[type(spec.default)], spec.read_only)
                                 for spec in ISCM_DRIVE_PARAMETERS}


def test_the_mode_defaults_to_the_clock_and_is_read_only():
    mode = SPECS['drive.mode']
    assert (mode.default, mode.choices, mode.read_only) == ('clock', DRIVE_MODES, True)
    with pytest.raises(ConfigError, match=r"^drive.mode = 'replay': must be one of"):
        mode.check('replay')
    assert SPECS['drive.crank_side'].choices == CRANK_SIDES
    assert SPECS['drive.joint'].default == DEFAULT_JOINT_NAMES[0]


@pytest.mark.parametrize('name, value', [
    ('drive.timeout', 0.0), ('drive.timeout', -1.0), ('drive.cutoff_frequency', 0.0),
    ('drive.max_rate', 0.0), ('drive.amplitude', -0.1), ('drive.frequency', 1001.0),
    ('drive.timeout', 1), ('drive.joint', ' ')])
def test_bad_values_are_refused_in_one_line_naming_the_parameter(name, value):
    with pytest.raises(ConfigError, match=f'^{re.escape(name)} = ') as error:
        SPECS[name].check(value)
    assert '\n' not in str(error.value)


def test_the_shaker_names_are_those_macpherson_node_already_uses():
    shaker = drive_parameters(('clock', 'joint_state'), 'lower_arm_joint', 'm', 0.02,
                              crank_side=False)
    names = {spec.name: spec for spec in shaker}
    assert 'drive.crank_side' not in names and names['drive.mode'].choices == (
        'clock', 'joint_state')
    for name, default in corner_parameters.DRIVE_DEFAULTS.items():
        assert names[name].default == default
    corner_rows = {spec.name: spec for spec in corner_parameters.CORNER_DRIVE_PARAMETERS}
    assert list(corner_rows) == list(names)
    assert corner_rows['drive.frequency'].maximum == names['drive.frequency'].maximum


def test_the_joint_role_is_crank_or_coupler():
    crank, _, coupler = DEFAULT_JOINT_NAMES
    assert drive_joint_role(crank, crank, coupler) == 'crank'
    assert drive_joint_role(coupler, crank, coupler) == 'coupler'
    with pytest.raises(ConfigError, match=r"^drive.joint = 'slider_joint': must be the crank"):
        drive_joint_role('slider_joint', crank, coupler)


def test_the_docs_table_lists_the_same_parameters():
    text = (Path(__file__).resolve().parents[2] / 'docs' / 'drives.md').read_text('utf-8')
    rows = re.findall(r'^\| `(drive\.\w+)` \| (\w+) \|.*\| (yes|no) \|$', text, re.MULTILINE)
    assert {name: (kind, flag == 'yes') for name, kind, flag in rows} == documented_rows()

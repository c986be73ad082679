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

"""The node-wide parameters: one table for both nodes, its docstring table = its specs."""

import re

from iscm_ros.interface import DEFAULT_JOINT_NAMES, MACPHERSON_JOINT_NAMES
from iscm_ros.parameters import ConfigError
from iscm_ros.parameters import iscm_node, macpherson_node, node_wide
from iscm_ros.parameters.node_wide import NODE_WIDE_NAMES
import pytest

#: The rows that differ per node only in their default and summary.
PER_NODE = ('joint_names', 'frame_id')


@pytest.mark.parametrize('table', [iscm_node, macpherson_node], ids=['iscm', 'macpherson'])
def test_both_nodes_declare_the_node_wide_rows_in_table_order(table):
    names = [spec.name for spec in table.PARAMETERS]
    positions = [names.index(name) for name in NODE_WIDE_NAMES]
    assert positions == list(range(positions[0], positions[0] + len(NODE_WIDE_NAMES)))
    for name in set(NODE_WIDE_NAMES) - set(PER_NODE):
        assert table.SPECS[name] is getattr(node_wide, name.upper())


def test_the_per_node_rows_differ_only_in_default_and_summary():
    iscm, corner = iscm_node.SPECS, macpherson_node.SPECS
    assert iscm['joint_names'].default == list(DEFAULT_JOINT_NAMES)
    assert corner['joint_names'].default == list(MACPHERSON_JOINT_NAMES)
    for name in PER_NODE:
        assert (iscm[name].read_only, iscm[name].validator) == (
            corner[name].read_only, corner[name].validator)


@pytest.mark.parametrize('table', [iscm_node, macpherson_node], ids=['iscm', 'macpherson'])
def test_the_config_holds_the_node_wide_values(table):
    config = table.build_config({'publish_rate': 250.0, 'marker_rate': 50.0})
    assert isinstance(config, node_wide.NodeWideConfig)
    assert (config.publish_rate, config.marker_divider) == (250.0, 5)
    assert config.joint_names == tuple(table.SPECS['joint_names'].default)
    with pytest.raises(ConfigError, match=r"^joint_names = \['a', 'a', 'b'\]: joint names "
                                          'must be distinct$'):
        table.build_config({'joint_names': ['a', 'a', 'b']})


def test_the_docstring_table_is_the_specs():
    rows = re.findall(r'^``(\w+)``\s+(.+?)\s{2,}(\S+)', node_wide.__doc__, re.MULTILINE)
    assert [name for name, _, _ in rows] == list(NODE_WIDE_NAMES)
    specs = node_wide.node_wide_parameters(DEFAULT_JOINT_NAMES, '', '')
    kinds = {bool: 'bool', float: 'double', str: 'string', list: 'string array'}
    for (name, kind, _), spec in zip(rows, specs):
        assert (name, kind) == (spec.name, kinds[type(spec.default)])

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
The package's layers import only downwards, read from every module's source with ast.

Order, lowest first: kinematics < suspension < ride < drives < parameters < node < tools
< launch_args (what every launch file declares and how it starts the nodes) < entry_points
(the console_scripts table, which starts nodes and tools).
A module may import its own layer and any lower one; ``iscm_ros/interface.py`` and
``iscm_ros/__init__.py`` are the shared base every layer may import, and they import no
layer.  Every import counts: at module level or inside a function, absolute or relative,
``from iscm_ros import parameters``, and ``importlib.import_module('iscm_ros...')`` /
``__import__`` with a literal name.
"""

import ast
from pathlib import Path
from typing import Iterator, Optional

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGE = 'iscm_ros'
#: The layers, lowest first ('ride', the quarter-car package, has its place); on top,
#: ``launch_args.py``, the launch files' common arguments and node start, and
#: ``entry_points.py``, setup.py's console_scripts, which start the nodes and the tools.
LAYERS = ('kinematics', 'suspension', 'ride', 'drives', 'parameters', 'node', 'tools',
          'launch_args', 'entry_points')
#: Modules of no layer that any layer may import; they import no layer themselves.
BASE = (PACKAGE, f'{PACKAGE}.interface')
BASE_RANK = -1


def module_name(path: Path) -> str:
    """Return the dotted name of a source file of the package (``__init__`` -> the package)."""
    parts = path.relative_to(REPO_ROOT).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def layer_of(module: str) -> Optional[str]:
    """Return the layer of a module of the package, 'base' for the base, None outside it."""
    if module in BASE:
        return 'base'
    parts = module.split('.')
    if parts[0] != PACKAGE:
        return None
    return parts[1]


def rank(layer: str) -> int:
    """Return the height of ``layer``: BASE_RANK for the base, its index in LAYERS."""
    return BASE_RANK if layer == 'base' else LAYERS.index(layer)


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """Return the module an ``ImportFrom`` reads from, relative imports resolved."""
    if not node.level:
        return node.module or ''
    parts = module.split('.')
    keep = len(parts) - node.level + (1 if is_package else 0)
    base = parts[:keep]
    return '.'.join(base + ([node.module] if node.module else []))


def imported_modules(source: str, module: str, is_package: bool = False) -> Iterator[str]:
    """Yield every package module ``source`` (the text of ``module``) imports, anywhere in it."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            origin = _absolute(node, module, is_package)
            if origin == PACKAGE:  # from iscm_ros import parameters: the names are modules
                yield from (f'{PACKAGE}.{alias.name}' for alias in node.names)
            else:
                yield origin
        elif (isinstance(node, ast.Call) and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and getattr(node.func, 'attr', getattr(node.func, 'id', None))
              in ('import_module', '__import__')):
            yield node.args[0].value


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Return one line per import of ``module`` that goes up (or out of the known layers)."""
    layer = layer_of(module)
    if layer != 'base' and layer not in LAYERS:
        return [f'{module} is in no layer: add {layer!r} to the order']
    found = []
    for target in imported_modules(source, module, is_package):
        target_layer = layer_of(target)
        if target_layer is None:
            continue  # not the package's
        if target_layer not in LAYERS and target_layer != 'base':
            found.append(f'{module} imports {target}, which is in no layer')
        elif layer == 'base' and target_layer != 'base':
            found.append(f'{module} (the shared base) imports {target} ({target_layer})')
        elif rank(target_layer) > rank(layer):
            found.append(f'{module} ({layer}) imports {target} ({target_layer}): '
                         f'{target_layer} is above {layer}')
    return found


def _sources() -> list[Path]:
    return sorted((REPO_ROOT / PACKAGE).rglob('*.py'))


def test_every_layer_of_the_order_that_exists_holds_modules():
    layers = {layer_of(module_name(path)) for path in _sources()}
    assert layers - {'base'} <= set(LAYERS), layers
    assert {'kinematics', 'suspension', 'drives', 'parameters', 'node', 'tools'} <= layers


@pytest.mark.parametrize('path', _sources(), ids=lambda p: str(p.relative_to(REPO_ROOT)))
def test_imports_go_only_downwards(path):
    module = module_name(path)
    assert violations(path.read_text(encoding='utf-8'), module,
                      path.name == '__init__.py') == []


@pytest.mark.parametrize('source, module, is_package, expected', [
    ('from iscm_ros.parameters import SPECS', 'iscm_ros.drives.crank_drive', False,
     'iscm_ros.drives.crank_drive (drives) imports iscm_ros.parameters (parameters): '
     'parameters is above drives'),
    ('def f():\n    from ..node import managed\n', 'iscm_ros.parameters.spec', False,
     'iscm_ros.parameters.spec (parameters) imports iscm_ros.node (node): '
     'node is above parameters'),
    ('from . import corner', 'iscm_ros.kinematics', True, None),
    ('from .. import tools', 'iscm_ros.node.example', False,
     'iscm_ros.node.example (node) imports iscm_ros.tools (tools): tools is above node'),
    ('import importlib\nimportlib.import_module("iscm_ros.tools.cli")',
     'iscm_ros.suspension.corner', False,
     'iscm_ros.suspension.corner (suspension) imports iscm_ros.tools.cli (tools): '
     'tools is above suspension'),
    ('from iscm_ros.kinematics import Geometry', 'iscm_ros.interface', False,
     'iscm_ros.interface (the shared base) imports iscm_ros.kinematics (kinematics)'),
    ('from iscm_ros.interface import NODE_NAME\nfrom iscm_ros import kinematics',
     'iscm_ros.suspension.corner', False, None),
    ('from iscm_ros.node import diagnostics', 'iscm_ros.node.example', False, None),
    ('import math', 'iscm_ros.gadgets.thing', False,
     "iscm_ros.gadgets.thing is in no layer: add 'gadgets' to the order"),
])
def test_the_check_names_the_pair(source, module, is_package, expected):
    """
    The check itself: an upward import anywhere is found and named, the rest pass.

    The modules checked are made up (``iscm_ros.node.example``): a real node module named
    here would count as reached by this ROS-free test (test_ros_marker).
    """
    assert violations(source, module, is_package) == ([] if expected is None else [expected])

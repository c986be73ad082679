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
The ``ros`` marker is right: a test carries it exactly when it needs ROS 2.

A test needs ROS when a module it can reach imports rclpy, a message package, launch or
ament_index_python (:func:`helpers.is_ros_module`).  What a test reaches, read from the
source: the imports of its module's top level, of its own body and of the module-level
functions, classes and conftest fixtures it names, at any depth, followed through this
package and the test helpers (ros_harness starts the node); a ``'iscm_ros.x'`` string
counts as a reach too (``python -m iscm_ros.x`` starts that module).  So
``pytest -m "not ros"`` runs exactly the tests that need no ROS.
"""

import ast
from pathlib import Path
from typing import Iterable, Optional

from helpers import is_ros_module
import pytest

TEST_ROOT = Path(__file__).resolve().parents[1]
REPO_ROOT = TEST_ROOT.parent
PACKAGE = 'iscm_ros'
DEFINITIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def _local_file(module: str) -> Optional[Path]:
    """Return the source of a module of this package or of test/, None for others."""
    if module.split('.')[0] == PACKAGE:
        base = REPO_ROOT.joinpath(*module.split('.'))
        for path in (base.with_suffix('.py'), base / '__init__.py'):
            if path.is_file():
                return path
        return None
    for folder in (TEST_ROOT, TEST_ROOT / 'support'):
        path = folder / f'{module}.py'
        if '.' not in module and path.is_file():
            return path
    return None


def _named_modules(nodes: Iterable[ast.AST], package: str = '') -> set[str]:
    """Return the modules imported (or named as 'iscm_ros.x' strings) anywhere in ``nodes``."""
    names = set()
    for node in (inner for outer in nodes for inner in ast.walk(outer)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                parent = package.split('.')[:len(package.split('.')) - node.level + 1]
                base = '.'.join(parent + ([base] if base else []))
            names.add(base)
            names.update(f'{base}.{alias.name}' for alias in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and node.value.startswith(PACKAGE + '.') and _local_file(node.value):
            names.add(node.value)
    # Importing a.b.c runs a/__init__ and a/b/__init__ first.
    return {'.'.join(name.split('.')[:end]) for name in names if name
            for end in range(1, name.count('.') + 2)}


def _reach(modules: set[str]) -> set[str]:
    """Close ``modules`` over the imports, at any depth, of the local ones."""
    seen, todo = set(), list(modules)
    while todo:
        module = todo.pop()
        if module in seen:
            continue
        seen.add(module)
        path = _local_file(module)
        if path is not None:
            package = module if path.name == '__init__.py' else module.rpartition('.')[0]
            todo += _named_modules([ast.parse(path.read_text(encoding='utf-8'))], package)
    return seen


def _definitions(tree: ast.Module) -> dict[str, ast.AST]:
    return {node.name: node for node in tree.body if isinstance(node, DEFINITIONS)}


def _carries_ros(nodes: Iterable[ast.AST]) -> bool:
    """Tell whether ``pytest.mark.ros`` appears in ``nodes``."""
    return any(isinstance(node, ast.Attribute) and node.attr == 'ros'
               and isinstance(node.value, ast.Attribute) and node.value.attr == 'mark'
               for outer in nodes for node in ast.walk(outer))


def _test_files() -> list[Path]:
    return sorted(path for path in TEST_ROOT.rglob('test_*.py'))


CONFTEST = ast.parse((TEST_ROOT / 'conftest.py').read_text(encoding='utf-8'))


def _mismatches(path: Path) -> list[str]:
    """Return one line per test of ``path`` whose ros marker disagrees with its reach."""
    tree = ast.parse(path.read_text(encoding='utf-8'))
    top_level = [node for node in tree.body if not isinstance(node, DEFINITIONS)]
    module_marked = _carries_ros(node for node in top_level if isinstance(node, ast.Assign)
                                 and any(getattr(target, 'id', '') == 'pytestmark'
                                         for target in node.targets))
    known = {**_definitions(CONFTEST), **_definitions(tree)}
    lines = []
    for test in (node for node in tree.body if isinstance(node, ast.FunctionDef)
                 and node.name.startswith('test')):
        used, todo = [], [test]
        while todo:  # the test and the helpers and fixtures it names, transitively
            node = todo.pop()
            used.append(node)
            names = {inner.id for inner in ast.walk(node) if isinstance(inner, ast.Name)}
            names |= {inner.arg for inner in ast.walk(node) if isinstance(inner, ast.arg)}
            todo += [known[name] for name in names
                     if name in known and known[name] not in used + todo]
        ros = sorted(module for module in _reach(_named_modules(top_level + used))
                     if is_ros_module(module))
        marked = module_marked or _carries_ros(test.decorator_list)
        if bool(ros) != marked:
            reason = f'reaches {ros[0]}' if ros else 'reaches no ROS module'
            lines.append(f'{path.relative_to(REPO_ROOT)}::{test.name}: '
                         f'{"marked" if marked else "not marked"} ros but {reason}')
    return lines


def test_the_reach_follows_the_package_and_the_harness():
    reach = _reach({'ros_harness'})
    assert 'iscm_ros.kinematics.closed_form' in reach and 'rclpy' in reach
    assert not [module for module in _reach({'iscm_ros.kinematics'}) if is_ros_module(module)]


@pytest.mark.parametrize('path', _test_files(), ids=lambda p: str(p.relative_to(TEST_ROOT)))
def test_ros_marker_matches_what_the_test_reaches(path):
    mismatches = _mismatches(path)
    assert not mismatches, '\n'.join(mismatches)

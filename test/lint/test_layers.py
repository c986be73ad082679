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

"""The maths and the parameter rules stay ROS-free: no rclpy, no message package."""

import ast
from pathlib import Path
import subprocess
import sys

from helpers import is_ros_module
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
PURE = ('iscm_ros/interface.py', 'iscm_ros/kinematics', 'iscm_ros/suspension', 'iscm_ros/drives',
        'iscm_ros/parameters', 'iscm_ros/ride')


def _pure_modules() -> list[Path]:
    modules = []
    for place in PURE:
        path = REPO_ROOT / place
        modules += sorted(path.rglob('*.py')) if path.is_dir() else [path]
    return modules


def test_the_pure_layers_exist():
    assert len(_pure_modules()) >= 8


@pytest.mark.parametrize('path', _pure_modules(), ids=lambda p: str(p.relative_to(REPO_ROOT)))
def test_no_ros_import_in_the_source(path):
    tree = ast.parse(path.read_text(encoding='utf-8'))
    imported = [alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names]
    imported += [node.module for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom) and node.module and not node.level]
    assert not [name for name in imported if is_ros_module(name)]


def test_importing_the_pure_layers_loads_no_ros_module():
    # What the source does not name may still come in through another module.
    names = ['iscm_ros.' + '.'.join(path.relative_to(REPO_ROOT / 'iscm_ros')
                                    .with_suffix('').parts).replace('.__init__', '')
             for path in _pure_modules()]
    names = [name.removesuffix('.__init__') for name in names]
    code = ('import sys\n'
            f'for name in {names!r}: __import__(name)\n'
            'print("\\n".join(sorted(sys.modules)))')
    result = subprocess.run([sys.executable, '-c', code], cwd=REPO_ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    loaded = result.stdout.split()
    assert 'iscm_ros.kinematics.closed_form' in loaded
    assert not [name for name in loaded if is_ros_module(name)]

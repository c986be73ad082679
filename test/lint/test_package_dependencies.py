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

"""package.xml and setup.py declare the same Python dependencies, runtime and test alike."""

import ast
from pathlib import Path

from catkin_pkg.package import parse_package
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]

#: rosdep key of each PyPI distribution named in setup.py (ros/rosdistro rosdep/python.yaml,
#: checked against its 2026-08-22 copy).  ``mcap`` has no key of its own: rosdistro's
#: ``mcap-ros2-support`` (a pip key) installs it as that package's dependency.
ROSDEP_KEYS = {
    'catkin_pkg': 'python3-catkin-pkg',
    'hypothesis': 'python3-hypothesis',
    'lxml': 'python3-lxml',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'mcap-ros2-support',
    'mcap-ros2-support': 'mcap-ros2-support',
    'numpy': 'python3-numpy',
    'packaging': 'python3-packaging',
    'pillow': 'python3-pil',
    'pytest': 'python3-pytest',
    'pytest-xdist': 'python3-pytest-xdist',
    'pyyaml': 'python3-yaml',
    'rosbags': 'python3-rosbags-pip',
    'scipy': 'python3-scipy',
    'yourdfpy': 'python3-yourdfpy-pip',
}
#: Python keys of rosdistro not spelled python3-*.
PYTHON_ONLY_KEYS = {'mcap-ros2-support'}
#: In install_requires by the ament_python template (it builds the package); nothing imports it.
BUILD_ONLY = {'setuptools'}


def _setup_keywords() -> dict:
    """Return the literal keyword arguments of the setup() call in setup.py."""
    tree = ast.parse((REPO_ROOT / 'setup.py').read_text(encoding='utf-8'))
    call = next(node for node in ast.walk(tree) if isinstance(node, ast.Call)
                and getattr(node.func, 'id', '') == 'setup')
    return {keyword.arg: ast.literal_eval(keyword.value) for keyword in call.keywords
            if keyword.arg in ('install_requires', 'extras_require')}


def _python_keys(dependencies) -> set[str]:
    """Return the rosdep keys of Python packages among package.xml dependencies."""
    return {dependency.name for dependency in dependencies
            if dependency.name.startswith('python3-') or dependency.name in PYTHON_ONLY_KEYS}


@pytest.fixture(scope='module')
def manifest():
    return parse_package(str(REPO_ROOT / 'package.xml'))


def test_every_distribution_has_a_rosdep_key():
    keywords = _setup_keywords()
    named = set(keywords['install_requires']) - BUILD_ONLY
    named |= {name for names in keywords['extras_require'].values() for name in names}
    assert named <= set(ROSDEP_KEYS), sorted(named - set(ROSDEP_KEYS))


def test_runtime_dependencies_agree(manifest):
    runtime = set(_setup_keywords()['install_requires']) - BUILD_ONLY
    assert {ROSDEP_KEYS[name] for name in runtime} == _python_keys(manifest.exec_depends)


def test_test_dependencies_agree(manifest):
    extras = _setup_keywords()['extras_require']
    assert set(extras) == {'test'}, 'package.xml has no optional runtime dependencies'
    assert {ROSDEP_KEYS[name] for name in extras['test']} == _python_keys(manifest.test_depends)

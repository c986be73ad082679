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
The pins install on every supported Python, and the package needs nothing but its declared keys.

``requirements/python-versions`` lists the Python versions ``scripts/setup_venv.sh`` accepts.
For each one, every platform-specific wheel that ``requirements/*.txt`` resolves to on this
machine (``pip install --dry-run --report``) must exist on the index for that version
(``pip install --dry-run --no-deps --only-binary=:all: --python-version X``: pip's finder,
reading the index's metadata, downloads no wheel); pure wheels and sdists must allow it
(``Requires-Python``).  So a pin without a wheel for a supported Python fails.
Without any index answering (no network) those tests skip, saying so; any other pip
failure fails them.

Beside the pip venv, the package must work from a system install (``/opt/ros/jazzy`` and
``rosdep install --from-paths src -y --ignore-src``): every module the package, its launch
files and its tests import is the standard library, a ROS package or a Python package whose
rosdep key ``package.xml`` declares (a ROS package's module bears the package's name).
"""

import ast
from functools import lru_cache
import json
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ElementTree

from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name
from packaging.version import Version
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
REQUIREMENTS = (REPO_ROOT / 'requirements' / 'ros.txt', REPO_ROOT / 'requirements' / 'test.txt')
VERSIONS_FILE = REPO_ROOT / 'requirements' / 'python-versions'
PIP = [sys.executable, '-m', 'pip', '--disable-pip-version-check', '--no-input',
       '--retries', '2', '--timeout', '30']
#: pip's words for "the index did not answer", as opposed to "it has no such file".
NO_ANSWER = re.compile(r'NewConnectionError|ConnectTimeout|ReadTimeout|Max retries exceeded'
                       r'|Temporary failure in name resolution|Network is unreachable'
                       r'|Could not fetch URL|ProxyError|SSLError')

#: rosdep key of each non-ROS module the package imports (ros/rosdistro rosdep/python.yaml).
PYTHON_KEYS = {
    'catkin_pkg': 'python3-catkin-pkg',
    'hypothesis': 'python3-hypothesis',
    'lxml': 'python3-lxml',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'mcap-ros2-support',  # rosdistro has no key for mcap: it comes with this one
    'mcap_ros2': 'mcap-ros2-support',
    'numpy': 'python3-numpy',
    'packaging': 'python3-packaging',
    'PIL': 'python3-pil',
    'pytest': 'python3-pytest',
    'rosbags': 'python3-rosbags-pip',
    'scipy': 'python3-scipy',
    'yaml': 'python3-yaml',
    'yourdfpy': 'python3-yourdfpy-pip',
}
#: Imported by setup.py only: ament_python's build tool, not a dependency.
BUILD_ONLY = {'setuptools'}
#: Directories whose imports need exec_depend keys; test/ may use test_depend keys too.
RUNTIME_SOURCES = ('iscm_ros', 'launch')
TEST_SOURCES = ('test',)


def supported_versions() -> list[str]:
    """Return the ``3.X`` lines of requirements/python-versions, oldest first."""
    lines = VERSIONS_FILE.read_text(encoding='utf-8').splitlines()
    return [line.strip() for line in lines if re.fullmatch(r'\d+\.\d+', line.strip())]


def _pip(*args: str, timeout: float = 600.0) -> subprocess.CompletedProcess:
    result = subprocess.run(PIP + list(args), capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0 and NO_ANSWER.search(result.stdout + result.stderr):
        pytest.skip('no package index answers (network): '
                    + NO_ANSWER.search(result.stdout + result.stderr).group(0))
    return result


@lru_cache(maxsize=None)
def _resolved() -> tuple[dict, ...]:
    """Return what requirements/*.txt resolve to on this machine (pip's install report)."""
    with tempfile.TemporaryDirectory() as scratch:
        report = Path(scratch) / 'report.json'
        args = ['install', '--dry-run', '--ignore-installed', '--quiet', '--report',
                str(report)]
        for path in REQUIREMENTS:
            args += ['-r', str(path)]
        result = _pip(*args)
        assert result.returncode == 0, result.stderr[-3000:]
        return tuple(json.loads(report.read_text(encoding='utf-8'))['install'])


def _file_name(item: dict) -> str:
    return item['download_info']['url'].rsplit('/', 1)[1]


def _is_platform_wheel(item: dict) -> bool:
    name = _file_name(item)
    return name.endswith('.whl') and not name.endswith('-none-any.whl')


def _pin(item: dict) -> str:
    return f'{item["metadata"]["name"]}=={item["metadata"]["version"]}'


def _key(item: dict) -> tuple:
    """Return the (canonical name, version) of a report item, as a wheel file name has it."""
    return canonicalize_name(item['metadata']['name']), Version(item['metadata']['version'])


def test_the_supported_versions_are_consecutive_and_include_this_python():
    versions = supported_versions()
    assert versions, f'{VERSIONS_FILE} lists no version'
    minors = [int(version.split('.')[1]) for version in versions]
    assert all(version.startswith('3.') for version in versions)
    assert minors == list(range(minors[0], minors[-1] + 1)), versions
    assert f'{sys.version_info.major}.{sys.version_info.minor}' in versions


@pytest.mark.parametrize('path', sorted(
    path for top in RUNTIME_SOURCES + TEST_SOURCES + ('setup.py',)
    for path in ((REPO_ROOT / top).rglob('*.py') if (REPO_ROOT / top).is_dir()
                 else [REPO_ROOT / top])), ids=lambda path: str(path.relative_to(REPO_ROOT)))
def test_the_source_parses_as_the_oldest_supported_python(path):
    # Best effort (ast's feature_version refuses most, not all, newer syntax): the suite
    # run on each version is the real check.
    oldest = tuple(int(part) for part in supported_versions()[0].split('.'))
    ast.parse(path.read_text(encoding='utf-8'), filename=str(path), feature_version=oldest)


@pytest.mark.slow
@pytest.mark.skipif(sys.prefix == sys.base_prefix,
                    reason='not a virtual environment: the pins are the pip route, a system '
                           'install takes its packages from rosdep')
@pytest.mark.parametrize('version', supported_versions())
def test_every_pin_installs_on_every_supported_python(version):
    items = _resolved()
    # Unpinned dependencies resolve per interpreter (networkx 3.7 and contourpy 1.4 on 3.12
    # need 3.12; 3.11 gets 3.6.1 and 1.3.3): pins must fit every version exactly, the rest
    # only need some wheel for it.
    pinned = {canonicalize_name(re.split(r'[\[=<>!~ ;]', line.strip(), 1)[0])
              for path in REQUIREMENTS for line in path.read_text(encoding='utf-8').splitlines()
              if line.strip() and not line.lstrip().startswith('#')}

    def is_pinned(item: dict) -> bool:
        return canonicalize_name(item['metadata']['name']) in pinned

    def excluded(item: dict) -> bool:
        spec = item['metadata'].get('requires_python')
        return bool(spec) and Version(f'{version}.0') not in SpecifierSet(spec)

    # An unpinned dependency whose own Requires-Python excludes the version is one a marker
    # drops there (rosbags needs backports.zstd on Python < 3.14 only: <3.14 says so).
    platform = [item for item in items if _is_platform_wheel(item)
                and (is_pinned(item) or not excluded(item))]
    assert platform, 'the requirements resolve to no platform wheel: check the report'
    refused = [f'{_file_name(item)} requires Python {item["metadata"]["requires_python"]}'
               for item in items if not _is_platform_wheel(item) and is_pinned(item)
               and item['metadata'].get('requires_python')
               and Version(f'{version}.0') not in SpecifierSet(
                   item['metadata']['requires_python'])]
    assert not refused, f'Python {version}: {refused}'
    # pip's own finder, as an install on that version would choose, without downloading a
    # wheel (the index's metadata files answer --dry-run): one process for all the pins.
    wanted = [_pin(item) if is_pinned(item) else item['metadata']['name'] for item in platform]
    with tempfile.TemporaryDirectory() as scratch:
        pins, report = Path(scratch) / 'pins.txt', Path(scratch) / 'report.json'
        pins.write_text('\n'.join(wanted) + '\n', encoding='utf-8')
        result = _pip('install', '--dry-run', '--no-deps', '--only-binary=:all:',
                      '--ignore-requires-python', '--python-version', version, '--target',
                      str(Path(scratch) / 'target'), '--quiet', '--report', str(report),
                      '-r', str(pins))
        missing = re.findall(r'No matching distribution found for (\S+)', result.stderr)
        assert result.returncode == 0, (f'Python {version}: no wheel for {missing or "?"}; '
                                        + result.stderr[-2000:])
        chosen = json.loads(report.read_text(encoding='utf-8'))['install']
    found = {_key(item): _file_name(item) for item in chosen}
    for item in platform:
        if is_pinned(item):
            assert _key(item) in found, f'Python {version}: pip chose no {_pin(item)}'
    names = {name for name, _ in found}
    assert all(_key(item)[0] in names for item in platform)


# --- a system install needs only what package.xml declares --------------------------------
def _imported_top_levels(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding='utf-8'))
    names = {alias.name.split('.')[0] for node in ast.walk(tree)
             if isinstance(node, ast.Import) for alias in node.names}
    names |= {node.module.split('.')[0] for node in ast.walk(tree)
              if isinstance(node, ast.ImportFrom) and node.module and not node.level}
    return names


def _local_modules() -> set[str]:
    """Return the modules of this repository (the package, test helpers, conftest)."""
    return {'iscm_ros'} | {path.stem for path in (REPO_ROOT / 'test').rglob('*.py')}


def _declared() -> tuple[set[str], set[str]]:
    """Return package.xml's (runtime, test) dependency keys."""
    root = ElementTree.parse(REPO_ROOT / 'package.xml').getroot()
    keys = {tag: {element.text.strip() for element in root.iter(tag)}
            for tag in ('depend', 'exec_depend', 'test_depend', 'build_depend',
                        'buildtool_depend')}
    runtime = keys['depend'] | keys['exec_depend']
    return runtime, runtime | keys['test_depend']


@pytest.mark.parametrize('sources', [RUNTIME_SOURCES, TEST_SOURCES], ids=['runtime', 'test'])
def test_every_import_is_declared_in_package_xml(sources):
    runtime, with_tests = _declared()
    declared = runtime if sources == RUNTIME_SOURCES else with_tests
    local = _local_modules()
    undeclared = {}
    for top in sources:
        for path in sorted((REPO_ROOT / top).rglob('*.py')):
            for name in _imported_top_levels(path) - local - BUILD_ONLY:
                if name in sys.stdlib_module_names:
                    continue
                # A ROS package's Python module carries the package's name (its key).
                key = PYTHON_KEYS.get(name, name)
                if key not in declared:
                    undeclared.setdefault(f'{name} (key {key})', []).append(
                        str(path.relative_to(REPO_ROOT)))
    assert not undeclared, ('imports whose rosdep key package.xml does not declare '
                            f'({"exec" if sources == RUNTIME_SOURCES else "exec/test"}'
                            f'_depend): {undeclared}')

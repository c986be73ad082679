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
The workspace route of docs/deployment.md, step by step, through the real ``ros2`` tools.

A temporary workspace with the repository at ``src/iscm_ros`` (a symlink: where
``git clone ... iscm_ros`` puts it), ``colcon build --packages-select iscm_ros`` run in it
over the pip ROS environment (the venv on ``AMENT_PREFIX_PATH`` and ``PATH`` stands for
``source /opt/ros/jazzy/setup.bash``), then ``install/setup.bash`` sourced: the package
resolves to the workspace's install (its prefix, its Python module) and not to the venv's
pip install, and every check of the pip route (test/support/ros2_cases.py) passes over
the build: ``ros2 pkg executables`` and ``interface show``, ``ros2 run`` of every
executable (each tool's ``--help``, each node with its installed parameter file until it
works, then Ctrl-C, exit 0), ``ros2 launch`` of every launch file with its documented
arguments (topics at their rate, Ctrl-C, every process finished cleanly; each process
started from the workspace's ``lib/iscm_ros``), ``ros2 lifecycle`` through every
transition, ``ros2 param get/set/dump/load`` with a refused set, ``ros2 topic echo/hz``.
One build for the module (a fixture), in one xdist group (scripts/test.sh runs ``--dist
loadgroup``) so that a parallel run builds it once.
"""

import os
from pathlib import Path
import subprocess
import time

from iscm_ros.tools.ros_env import random_domain_id
import pytest
from ros2_cases import (check_launch, check_lifecycle, check_node_run, check_param,
                        check_pkg_executables_and_interfaces, check_tool_help,
                        check_topic_hz, launch_cases, NODES, TOOLS)
from ros2_cli import ros2, ros2_environment, run_ros2

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.xdist_group('colcon_workspace')]

REPO = Path(__file__).resolve().parents[2]
PACKAGE = 'iscm_ros'
BUILD_TIMEOUT_S = 300


def _sourced(workspace, base):
    """Return ``base`` as it is after ``source install/setup.bash`` in ``workspace``."""
    result = subprocess.run(['bash', '-c', '. install/setup.bash && env -0'], cwd=workspace,
                            env=base, capture_output=True, check=True, timeout=60)
    return dict(entry.split('=', 1) for entry in result.stdout.decode().split('\0')
                if '=' in entry)


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build the package as docs/deployment.md says, once; its root, log and environment."""
    ros2()  # skips (fails in CI) without the ros2 CLI, before the build
    root = tmp_path_factory.mktemp('ws')
    (root / 'src').mkdir()
    (root / 'src' / PACKAGE).symlink_to(REPO, target_is_directory=True)
    base = ros2_environment(random_domain_id())
    base['COLCON_HOME'] = str(root / 'colcon_home')  # no user-level colcon configuration
    start = time.monotonic()
    build = subprocess.run(['colcon', 'build', '--packages-select', PACKAGE], cwd=root,
                           env=base, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           timeout=BUILD_TIMEOUT_S)
    seconds = time.monotonic() - start
    assert build.returncode == 0, build.stdout + build.stderr
    print(f'colcon build: {seconds:.1f} s')
    return {'root': root, 'build': build.stdout, 'env': _sourced(root, base),
            'prefix': root / 'install' / PACKAGE}


def _env(workspace, domain):
    env = dict(workspace['env'])
    env['ROS_DOMAIN_ID'] = str(domain)
    return env


def _child_commands(pid):
    """Return the command lines of the processes whose parent is ``pid`` (from /proc)."""
    commands = []
    for entry in filter(str.isdigit, os.listdir('/proc')):
        try:
            with open(f'/proc/{entry}/stat', encoding='utf-8') as stream:
                parent = int(stream.read().rsplit(')', 1)[1].split()[1])
            if parent == pid:
                with open(f'/proc/{entry}/cmdline', 'rb') as stream:
                    commands.append(stream.read().decode().split('\0'))
        except (OSError, IndexError, ValueError):
            continue  # ended meanwhile
    return commands


def _config(workspace):
    """Return the workspace's installed config/ (share/iscm_ros/config)."""
    return str(workspace['prefix'] / 'share' / PACKAGE / 'config')


def _assert_runs_built(workspace, process, executable):
    """
    Check that ``process`` (ros2 run / launch) started the workspace's executables.

    ``executable`` names the one ros2 run starts; None: every ``lib/iscm_ros/`` child of a
    launch is the workspace's, and there is one.
    """
    lib = str(workspace['prefix'] / 'lib' / PACKAGE)
    ours = [word for command in _child_commands(process.process.pid) for word in command
            if f'/lib/{PACKAGE}/' in word]
    assert ours and all(word.startswith(lib + '/') for word in ours), ours
    if executable is not None:
        assert f'{lib}/{executable}' in ours, ours


def test_the_workspace_install_shadows_the_pip_install(workspace):
    assert f'Finished <<< {PACKAGE}' in workspace['build'], workspace['build']
    domain = random_domain_id()
    env = _env(workspace, domain)
    prefix = run_ros2(domain, ['pkg', 'prefix', PACKAGE], env=env)
    assert prefix.stdout.strip() == str(workspace['prefix']), prefix.stdout + prefix.stderr
    module = subprocess.run(['python3', '-c', 'import iscm_ros; print(iscm_ros.__file__)'],
                            env=env, cwd=workspace['root'], capture_output=True, text=True,
                            timeout=60, check=True)
    assert module.stdout.startswith(str(workspace['prefix'] / 'lib')), module.stdout


def test_ros2_pkg_executables_and_interface_show_of_the_build(workspace):
    domain = random_domain_id()
    check_pkg_executables_and_interfaces(domain, env=_env(workspace, domain))


def test_ros2_lifecycle_of_the_build(workspace):
    domain = random_domain_id()
    check_lifecycle(domain, env=_env(workspace, domain), cwd=workspace['root'])


def test_ros2_param_and_topic_echo_of_the_build(workspace, tmp_path):
    domain = random_domain_id()
    check_param(domain, _config(workspace), tmp_path, env=_env(workspace, domain),
                cwd=workspace['root'])


def test_ros2_topic_hz_of_the_build(workspace):
    domain = random_domain_id()
    check_topic_hz(domain, _config(workspace), env=_env(workspace, domain),
                   cwd=workspace['root'])


@pytest.mark.parametrize('tool', TOOLS)
def test_ros2_run_of_every_tool_of_the_build(workspace, tool):
    domain = random_domain_id()
    check_tool_help(domain, tool, env=_env(workspace, domain))


@pytest.mark.parametrize('executable', NODES)
def test_ros2_run_of_every_node_of_the_build(workspace, executable):
    domain = random_domain_id()
    check_node_run(domain, executable, _config(workspace), env=_env(workspace, domain),
                   cwd=workspace['root'],
                   started=lambda run: _assert_runs_built(workspace, run, executable))


@pytest.mark.parametrize('case', sorted(launch_cases('config')))
def test_ros2_launch_of_every_launch_file_of_the_build(workspace, case):
    domain = random_domain_id()
    check_launch(domain, case, _config(workspace), env=_env(workspace, domain),
                 cwd=workspace['root'], started=lambda launch: _assert_runs_built(
                     workspace, launch, None))

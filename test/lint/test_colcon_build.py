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
Build the package with colcon, as ROS 2 does, and check the install layout.

colcon is taken from the interpreter's own environment (the repo's .venv
when run through scripts/test.sh); the venv is an ament prefix, so it is put
on AMENT_PREFIX_PATH for the build and for the look-ups.
"""

import os
from pathlib import Path
import shutil
import stat
import subprocess
import sys

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGE = 'iscm_ros'
TIMEOUT_S = 300

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _colcon_executable():
    """Return the colcon next to this interpreter, else the one on PATH."""
    beside = Path(sys.executable).parent / 'colcon'
    if beside.is_file():
        return str(beside)
    found = shutil.which('colcon')
    if found is None:
        pytest.fail('colcon not found (run scripts/setup_venv.sh)')
    return found


def _prepend(path, current):
    return os.pathsep.join([str(path)] + ([current] if current else []))


def _colcon_env(workspace):
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = _prepend(sys.prefix, env.get('AMENT_PREFIX_PATH'))
    env['PATH'] = _prepend(Path(sys.executable).parent, env.get('PATH'))
    # Ignore any user-level colcon configuration (~/.colcon).
    env['COLCON_HOME'] = str(workspace / 'colcon_home')
    return env


def _run(args, env, cwd):
    proc = subprocess.run(
        args, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=TIMEOUT_S, check=False)
    assert proc.returncode == 0, (
        '%s exited %d:\n%s' % (' '.join(args), proc.returncode, proc.stdout))
    return proc.stdout


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Build iscm_ros once into a temporary colcon workspace."""
    ws = tmp_path_factory.mktemp('colcon_ws')
    env = _colcon_env(ws)
    output = _run(
        [_colcon_executable(), '--log-base', str(ws / 'log'), 'build',
         '--base-paths', str(REPO_ROOT),
         '--build-base', str(ws / 'build'),
         '--install-base', str(ws / 'install'),
         '--packages-select', PACKAGE,
         '--event-handlers', 'console_direct+'],
        env=env, cwd=ws)
    return {'root': ws, 'env': env, 'build_output': output,
            'install': ws / 'install'}


def test_colcon_identifies_ament_python(tmp_path):
    env = _colcon_env(tmp_path)
    output = _run(
        [_colcon_executable(), '--log-base', str(tmp_path / 'log'), 'list',
         '--base-paths', str(REPO_ROOT)],
        env=env, cwd=tmp_path)
    rows = [line.split('\t') for line in output.splitlines() if '\t' in line]
    ours = [row for row in rows if row[0] == PACKAGE]
    assert len(ours) == 1, 'colcon list found %r in:\n%s' % (ours, output)
    name, path, build_type = ours[0]
    assert Path(path).resolve() == REPO_ROOT
    # A package.xml that catkin_pkg cannot parse silently makes this
    # '(python)' instead.
    assert build_type == '(ros.ament_python)', output


def test_build_succeeds(workspace):
    assert 'Finished <<< %s' % PACKAGE in workspace['build_output'], \
        workspace['build_output']


def test_install_layout(workspace):
    prefix = workspace['install'] / PACKAGE
    share = prefix / 'share' / PACKAGE
    expected = [
        prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / PACKAGE,
        share / 'package.xml',
        share / 'config' / 'iscm.yaml',
        share / 'launch' / 'iscm.launch.py',
        share / 'config' / 'macpherson.yaml',
        share / 'config' / 'front_axle.yaml',
        share / 'launch' / 'macpherson.launch.py',
        share / 'launch' / 'front_axle.launch.py',
        share / 'config' / 'macpherson_damper_bump.csv',
        share / 'launch' / 'replay.launch.py',
        share / 'launch' / 'ride.launch.py',
        share / 'config' / 'quarter_car_iso.yaml',
    ]
    missing = [str(path) for path in expected if not path.is_file()]
    assert not missing, 'missing from the install: %s' % missing


@pytest.mark.parametrize('script', [
    'iscm_node', 'macpherson_node', 'iscm-sweep', 'iscm-bench', 'iscm-monitor', 'iscm-urdf',
    'iscm-replay', 'iscm-skyhook', 'iscm-ride-tradeoff'])
def test_console_scripts_in_lib(workspace, script):
    # ros2 run looks executables up in <prefix>/lib/<package>/.
    exe = workspace['install'] / PACKAGE / 'lib' / PACKAGE / script
    assert exe.is_file(), '%s not installed' % exe
    assert exe.stat().st_mode & stat.S_IXUSR, '%s is not executable' % exe
    shebang = exe.read_text().splitlines()[0]
    assert shebang.startswith('#!') and 'python' in shebang, shebang


def test_package_share_resolves_to_install(workspace, monkeypatch):
    prefix = workspace['install'] / PACKAGE
    monkeypatch.setenv(
        'AMENT_PREFIX_PATH', _prepend(prefix, os.environ.get('AMENT_PREFIX_PATH')))
    assert Path(get_package_prefix(PACKAGE)) == prefix
    assert Path(get_package_share_directory(PACKAGE)) == prefix / 'share' / PACKAGE


def test_setup_bash_puts_package_on_ament_prefix_path(workspace):
    install = workspace['install']
    script = (
        '. "%s" && python -c "from ament_index_python.packages import '
        'get_package_share_directory as g; print(g(\'%s\'))"'
        % (install / 'setup.bash', PACKAGE))
    output = _run(['bash', '-c', script], env=workspace['env'], cwd=workspace['root'])
    assert output.strip().splitlines()[-1] == str(install / PACKAGE / 'share' / PACKAGE)


def test_installed_executable_runs_like_ros2_run(workspace):
    """Start lib/iscm_ros/iscm_node with the installed config, as `ros2 run` would."""
    from sensor_msgs.msg import JointState

    from ros_harness import assert_matches_kinematics, Listener, NodeProcess, random_domain_id

    prefix = workspace['install'] / PACKAGE
    site_packages = next(prefix.glob('lib/python3*/site-packages'))
    domain = random_domain_id()
    node = NodeProcess(domain, executable=[str(prefix / 'lib' / PACKAGE / 'iscm_node')],
                       params_file=str(prefix / 'share' / PACKAGE / 'config' / 'iscm.yaml'),
                       namespace='/colcon')
    node.env['PYTHONPATH'] = _prepend(site_packages, node.env.get('PYTHONPATH'))
    node.env['AMENT_PREFIX_PATH'] = _prepend(prefix, workspace['env']['AMENT_PREFIX_PATH'])
    with Listener(domain) as listener, node:
        listener.subscribe('/colcon/joint_states', JointState)
        messages = listener.wait_for_messages('/colcon/joint_states', 20)
        status, _ = node.stop()
    assert len(messages) >= 20
    assert_matches_kinematics(messages)
    assert status == 0
    assert 'configured' in node.stderr

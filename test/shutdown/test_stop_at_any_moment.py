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
Every installed executable stops cleanly at any moment of its life (issue 18).

Each executable runs in its own process, started as a user starts it (the console script
in the venv, realistic arguments), and is stopped at seeded random moments 0-3 s after
its start by SIGINT, SIGTERM, a double SIGINT, and a SIGINT it inherited as ignored (a
script's ``cmd &``).  It must exit 0 once its node exists (128 + the signal before, or
when it is a tool that computes a result and is aborted), print no traceback, leave no
process of its group and no half-written file (:mod:`signal_sweep`).  The seed is printed
(set ISCM_SIGNAL_SEED to repeat a sweep).  All executables share one pool of parallel
processes (most of a run is waiting for its moment).  Every launch file in ``launch/``
is swept the same way through ``ros2 launch`` (Ctrl-C, SIGINT, double SIGINT; every
child must have "finished cleanly"), where the ros2 launch tools are installed, with the
moments counted from when launch has started the file's every process (see
:mod:`signal_sweep` for why).

The default suite runs 5 moments per executable and signal (launch files: SIGINT only);
``-m long`` runs the long form, 20 moments of every variant (test/conftest.py leaves the
``long`` tests out unless the ``-m`` expression names them).
"""

import csv
import os
import random
import shutil
import sys
import xml.etree.ElementTree as ElementTree

from iscm_ros.entry_points import EXECUTABLES
from PIL import Image
import pytest
from signal_sweep import (cases, describe, Executable, launch_problems, LAUNCH_VARIANTS,
                          problems, sweep, WORKERS)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config')
LAUNCH_DIR = os.path.join(REPO, 'launch')
SHORT_MOMENTS = 5
LONG_MOMENTS = 20
#: What ros2 launch logs for each process it starts; the moments count from the last.
LAUNCH_STARTED = 'process started with pid'
#: How long ros2 launch waits for a child to stop after its SIGINT, then SIGTERM [s].
LAUNCH_STOP_S = 20.0
#: Parallel launches (each starts up to 5 processes; 2 shared cores).
LAUNCH_WORKERS = 4
#: The processes each launch file starts (with its default arguments).
#: Extra arguments per launch file: the ride plant at 100 Hz, not its 1 kHz default (the
#: stop is the same; 1 kHz with its controller would starve the sweep's other launches).
LAUNCH_ARGUMENTS = {'ride.launch.py': ['publish_rate:=100.0']}
LAUNCH_PROCESSES = {'four_corners.launch.py': 4, 'front_axle.launch.py': 2,
                    'iscm.launch.py': 1, 'macpherson.launch.py': 1, 'replay.launch.py': 2,
                    'ride.launch.py': 2}


def _installed(name: str) -> str:
    found = shutil.which(name, path=os.path.dirname(sys.executable)) or shutil.which(name)
    if found is None:
        pytest.fail(f'{name} is not installed: run scripts/setup_venv.sh first')
    return found


def _csv_rows(rows: int):
    def check(path: str):
        with open(path, encoding='utf-8', newline='') as stream:
            text = stream.read()
        table = list(csv.reader(text.splitlines()))
        if not text.endswith('\n') or len(table) != rows + 1 or \
                len({len(row) for row in table}) != 1:
            return f'{os.path.basename(path)}: incomplete CSV ({len(table)} lines)'
        return None
    return check


def _csv_complete(path: str):
    with open(path, encoding='utf-8', newline='') as stream:
        text = stream.read()
    table = list(csv.reader(text.splitlines()))
    if not text.endswith('\n') or len(table) < 2 or len({len(row) for row in table}) != 1:
        return f'{os.path.basename(path)}: incomplete CSV ({len(table)} lines)'
    return None


def _mcap(path: str):
    from mcap.reader import make_reader
    try:
        with open(path, 'rb') as stream:
            make_reader(stream).get_summary()
            stream.seek(0)
            for _ in make_reader(stream).iter_messages():
                pass
    except Exception as error:  # noqa: B902 - any reader failure is an incomplete file
        return f'{os.path.basename(path)}: unreadable MCAP ({error})'
    return None


def _png(path: str):
    try:
        with Image.open(path) as image:
            image.load()
    except (OSError, SyntaxError) as error:
        return f'{os.path.basename(path)}: incomplete PNG ({error})'
    return None


def _xml(path: str):
    try:
        ElementTree.parse(path)
    except ElementTree.ParseError as error:
        return f'{os.path.basename(path)}: incomplete URDF ({error})'
    return None


def executables() -> dict[str, Executable]:
    """Return every console script with the arguments and outputs it is tested with."""
    macpherson = os.path.join(CONFIG, 'macpherson.yaml')
    return {
        'iscm_node': Executable('iscm_node', [_installed('iscm_node')], True, 'configured'),
        'macpherson_node': Executable('macpherson_node', [_installed('macpherson_node')],
                                      True, 'configured'),
        # Between loops too: the 2 s recording at twice its speed loops every second.
        'iscm-replay': Executable('iscm-replay', [
            _installed('iscm-replay'), '--loop', '--rate-scale', '2', '--wait-subscribers',
            '0.5', os.path.join(CONFIG, 'macpherson_damper_bump.csv')], True, 'rows of'),
        'iscm-monitor': Executable('iscm-monitor', [_installed('iscm-monitor')], True,
                                   'Ctrl-C to quit'),
        'iscm-record': Executable('iscm-record', [_installed('iscm-record'), '-o', 'run.mcap'],
                                  True, 'Ctrl-C to stop', outputs={'run.mcap': _mcap}),
        'iscm-skyhook': Executable('iscm-skyhook', [_installed('iscm-skyhook')], True,
                                   'skyhook: gain'),
        'iscm-ride-tradeoff': Executable('iscm-ride-tradeoff', [
            _installed('iscm-ride-tradeoff'), '--params-file',
            os.path.join(CONFIG, 'quarter_car_iso.yaml'), '--duration', '2', '--plot',
            'tradeoff.png'], False, outputs={'tradeoff.png': _png}),
        'iscm-sweep': Executable('iscm-sweep', [
            _installed('iscm-sweep'), '--csv', 'sweep.csv', '--plot', 'sweep.png'], False,
            outputs={'sweep.csv': _csv_rows(501), 'sweep.png': _png}),
        'iscm-suspension': Executable('iscm-suspension', [
            _installed('iscm-suspension'), '--params-file', macpherson, '--csv',
            'corner.csv', '--plot', 'corner.png'], False,
            outputs={'corner.csv': _csv_rows(161), 'corner.png': _png}),
        'iscm-urdf': Executable('iscm-urdf', [_installed('iscm-urdf'), '-o', 'iscm.urdf'],
                                False, outputs={'iscm.urdf': _xml}),
        'macpherson-urdf': Executable('macpherson-urdf', [
            _installed('macpherson-urdf'), '-o', 'corner.urdf'], False,
            outputs={'corner.urdf': _xml}),
        'iscm-ride': Executable('iscm-ride', [
            _installed('iscm-ride'), '--params-file', os.path.join(CONFIG, 'quarter_car.yaml'),
            '--csv', 'ride.csv', '--plot', 'ride.png'], False,
            outputs={'ride.csv': _csv_complete, 'ride.png': _png}),
        # The node section: the bench's own rclpy node and the node processes it starts
        # (none may outlive it).
        'iscm-bench': Executable('iscm-bench', [
            _installed('iscm-bench'), '--sections', 'nodes', '--rates', '100', '--executor',
            'events', '--duration', '0.3', '--warmup', '0.1'], False),
    }


def _installed_prefix(tmp_path_factory) -> str:
    """
    Return an ament prefix where ``ros2 launch`` finds the installed package.

    A pip install puts the executables in the venv's bin/, and ros2 launch looks in
    <prefix>/lib/iscm_ros/: unless the venv has that, a temporary prefix links both.
    """
    if os.path.isdir(os.path.join(sys.prefix, 'lib', 'iscm_ros')):
        return sys.prefix
    prefix = tmp_path_factory.mktemp('prefix')
    index = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / 'iscm_ros').touch()
    (prefix / 'share' / 'iscm_ros').symlink_to(os.path.join(sys.prefix, 'share', 'iscm_ros'))
    libexec = prefix / 'lib' / 'iscm_ros'
    libexec.mkdir(parents=True)
    for name in EXECUTABLES:
        (libexec / name).symlink_to(_installed(name))
    return str(prefix)


def launch_files(tmp_path_factory, variants=LAUNCH_VARIANTS) -> list[Executable]:
    """Return every launch file as ``ros2 launch iscm_ros FILE`` (skip: no ros2 launch)."""
    ros2 = shutil.which('ros2', path=os.path.dirname(sys.executable))
    try:
        import launch  # noqa: F401
    except ImportError:
        ros2 = None
    if ros2 is None:
        pytest.skip('the ros2 launch tools are not installed (bash ../shared/ros2_cli/'
                    'install.sh .venv installs them)')
    prefix = _installed_prefix(tmp_path_factory)
    env = {'AMENT_PREFIX_PATH': os.pathsep.join(
        [prefix] + [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
                    if p])}
    names = sorted(name for name in os.listdir(LAUNCH_DIR) if name.endswith('.launch.py'))
    assert set(names) == set(LAUNCH_PROCESSES), 'LAUNCH_PROCESSES: one entry per launch file'
    # A busy machine may take longer than launch's 5 s to stop a starved child: that is
    # load, not a stop that fails (a hung child still fails, LAUNCH_STOP_S later).
    timeouts = [f'sigterm_timeout:={LAUNCH_STOP_S:g}', f'sigkill_timeout:={LAUNCH_STOP_S:g}']
    return [Executable(name, [ros2, 'launch', 'iscm_ros', name] + timeouts
                       + LAUNCH_ARGUMENTS.get(name, []), True, 'configured',
                       variants=variants, env=env,
                       started=(LAUNCH_STARTED, LAUNCH_PROCESSES[name]), check=launch_problems,
                       upstream_variants=('double SIGINT',))
            for name in names]


def _seed() -> int:
    return int(os.environ.get('ISCM_SIGNAL_SEED') or random.SystemRandom().randrange(2**31))


def _check(executables: list[Executable], count: int, workers: int = WORKERS) -> None:
    seed = _seed()
    print(f'seed {seed} (ISCM_SIGNAL_SEED={seed} repeats it): {count} moments of '
          f'{sum(len(e.variants) for e in executables)} (executable, variant) pairs')
    outcomes = sweep(cases(executables, seed, count), workers)
    for executable in executables:
        mine = [o for o in outcomes if o.case.executable is executable]
        early = sum(not (o.handlers_installed or o.resent or o.exited_before_signal)
                    for o in mine)
        print(f'{executable.name}: {len(mine)} runs; {sum(o.ready for o in mine)} once '
              f'ready, {early} in interpreter start-up, {sum(o.resent for o in mine)} '
              f'ignored SIGINT re-sent, {sum(o.exited_before_signal for o in mine)} done '
              f'before it, {sum(bool(o.children_starting) for o in mine)} with a child '
              f'starting')
    failures = [describe(o, found) for o in outcomes if (found := problems(o))]
    assert not failures, f'seed {seed}: {len(failures)} of {len(outcomes)} runs:\n' + \
        '\n'.join(failures)


@pytest.mark.ros
def test_every_console_script_is_covered():
    assert set(executables()) == set(EXECUTABLES)


@pytest.mark.ros
@pytest.mark.slow
def test_every_executable_stops_cleanly_at_random_moments():
    _check(list(executables().values()), SHORT_MOMENTS)


@pytest.mark.ros
@pytest.mark.slow
def test_every_launch_file_stops_cleanly_at_random_moments(tmp_path_factory):
    _check(launch_files(tmp_path_factory, variants=('SIGINT',)), SHORT_MOMENTS, LAUNCH_WORKERS)


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.long
def test_every_executable_stops_cleanly_at_many_random_moments():
    _check(list(executables().values()), LONG_MOMENTS)


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.long
def test_every_launch_file_stops_cleanly_at_many_random_moments(tmp_path_factory):
    _check(launch_files(tmp_path_factory), LONG_MOMENTS, LAUNCH_WORKERS)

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
(set ISCM_SIGNAL_SEED to repeat a sweep).  The default suite runs 5 moments per
executable and signal; ``--long`` (or ISCM_LONG=1) adds 20 (the ``long`` marker).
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
from signal_sweep import describe, Executable, problems, sweep, VARIANTS

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config')
SHORT_MOMENTS = 5
LONG_MOMENTS = 20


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
        # The node section: the bench's own rclpy node and the node processes it starts
        # (none may outlive it).
        'iscm-bench': Executable('iscm-bench', [
            _installed('iscm-bench'), '--sections', 'nodes', '--rates', '100', '--executor',
            'events', '--duration', '0.3', '--warmup', '0.1'], False),
    }


def _seed() -> int:
    return int(os.environ.get('ISCM_SIGNAL_SEED') or random.SystemRandom().randrange(2**31))


def _check(name: str, count: int) -> None:
    executable = executables()[name]
    seed = _seed()
    print(f'{name}: seed {seed} (ISCM_SIGNAL_SEED={seed} repeats it), {count} moments '
          f'x {len(VARIANTS)} variants')
    outcomes = sweep(executable, seed, count)
    early = sum(not (o.handlers_installed or o.resent or o.exited_before_signal)
                for o in outcomes)
    finished = sum(o.exited_before_signal for o in outcomes)
    resent = sum(o.resent for o in outcomes)
    ready = sum(o.ready for o in outcomes)
    print(f'{name}: {len(outcomes)} runs; {ready} after the node existed, {early} during '
          f'interpreter start-up, {resent} ignored SIGINT re-sent, {finished} done before it')
    failures = [describe(o, found) for o in outcomes if (found := problems(o))]
    assert not failures, f'seed {seed}: {len(failures)} of {len(outcomes)} runs:\n' + \
        '\n'.join(failures)


def test_every_console_script_is_covered():
    assert set(executables()) == set(EXECUTABLES)


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.parametrize('name', sorted(EXECUTABLES))
def test_stops_cleanly_at_random_moments(name):
    _check(name, SHORT_MOMENTS)


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.long
@pytest.mark.parametrize('name', sorted(EXECUTABLES))
def test_stops_cleanly_at_many_random_moments(name):
    _check(name, LONG_MOMENTS)

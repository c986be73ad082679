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
The real ``ros2`` command-line tools in tests: found, run as a user runs them, or skipped.

``ros2`` (run, launch, topic, param, lifecycle, pkg, interface) and ``launch`` have no
wheels: scripts/setup_venv.sh installs them from the sources that
``scripts/ros2_cli_dir.sh`` finds (ISCM_ROS2_CLI, ../shared/ros2_cli beside the repository,
/work/shared/ros2_cli).  :func:`ros2` returns the installed executable, or skips the test
saying why when this machine has no such sources.  In CI (``CI`` set) a missing tool
fails instead: CI has the sources, so a skip there would hide a broken install.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from typing import Any, Optional, Sequence

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # this file is in test/


def ros2_cli_dir() -> str:
    """Return the ros2 CLI sources' folder scripts/ros2_cli_dir.sh finds, or ''."""
    result = subprocess.run(['bash', os.path.join(REPO, 'scripts', 'ros2_cli_dir.sh')],
                            capture_output=True, text=True, check=False)
    return result.stdout.strip()


def ros2() -> str:
    """Return the ``ros2`` executable; skip (fail in CI) the test when there is none."""
    found = shutil.which('ros2', path=os.path.dirname(sys.executable)) or shutil.which('ros2')
    if found:
        return found
    source = ros2_cli_dir()
    if source:
        reason = (f'the ros2 CLI sources are at {source} but ros2 is not installed in '
                  f'{sys.prefix}: run scripts/setup_venv.sh')
    else:
        reason = ('no ros2 CLI on this machine: no ISCM_ROS2_CLI, ../shared/ros2_cli or '
                  '/work/shared/ros2_cli (ros2 launch/run/lifecycle have no wheels)')
    if os.environ.get('CI'):
        pytest.fail(f'CI must run the ros2 CLI tests: {reason}')
    pytest.skip(reason)


def ros2_environment(domain_id: int) -> dict[str, str]:
    """Return an isolated environment where ``ros2`` finds the installed package."""
    from iscm_ros.tools.ros_env import isolated_environment
    env = isolated_environment(domain_id)
    prefix = sys.prefix
    paths = env.get('AMENT_PREFIX_PATH', '')
    if prefix not in paths.split(os.pathsep):
        env['AMENT_PREFIX_PATH'] = prefix + (os.pathsep + paths if paths else '')
    env['PATH'] = os.path.dirname(sys.executable) + os.pathsep + env.get('PATH', '')
    return env


def run_ros2(domain_id: int, args: Sequence[str], timeout: float = 60.0,
             env: Optional[dict[str, str]] = None) -> subprocess.CompletedProcess:
    """Run ``ros2 ARGS`` to its end; return it (stdout, stderr, returncode)."""
    return subprocess.run([ros2(), *args], env=env or ros2_environment(domain_id),
                          capture_output=True, text=True, timeout=timeout, check=False)


class Ros2Process:
    """A long-running ``ros2 ...`` (launch, run) in its own process; a context manager."""

    def __init__(self, domain_id: int, args: Sequence[str],
                 env: Optional[dict[str, str]] = None, cwd: Optional[str] = None) -> None:
        self.args = [ros2(), *args]
        self.env = env or ros2_environment(domain_id)
        self.cwd = cwd
        self.process: Optional[subprocess.Popen] = None
        self.output = ''

    def __enter__(self) -> 'Ros2Process':
        # A process group of its own, as a terminal's foreground job: Ctrl-C reaches
        # ros2 and the processes it started (ros2 run's executable) at once.
        self.process = subprocess.Popen(self.args, env=self.env, cwd=self.cwd,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        text=True, start_new_session=True)
        return self

    def interrupt(self, timeout: float = 60.0) -> tuple[int, float]:
        """
        Send SIGINT to the group (Ctrl-C), wait; return (exit status, seconds it took).

        The wait is long: a fresh CI run beside a busy core saw ``ros2 launch`` of the
        four corners still ending its processes 30 s after Ctrl-C.
        """
        assert self.process is not None
        start = time.monotonic()
        os.killpg(self.process.pid, signal.SIGINT)
        try:
            self.output, _ = self.process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self._kill()
            raise
        return self.process.returncode, time.monotonic() - start

    def _kill(self) -> None:
        assert self.process is not None
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.output, _ = self.process.communicate()

    def __exit__(self, *exc: Any) -> None:
        if self.process is not None and self.process.poll() is None:
            self._kill()
        elif self.process is not None:
            try:  # nothing the group started outlives the test
                os.killpg(self.process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def assert_clean_exit(launch: Ros2Process) -> float:
    """Ctrl-C a ``ros2 launch``: exit 0, every process it started 'finished cleanly'."""
    status, seconds = launch.interrupt()
    started = re.findall(r'process started with pid \[(\d+)\]', launch.output)
    cleanly = re.findall(r'process has finished cleanly \[pid (\d+)\]', launch.output)
    assert status == 0, launch.output[-3000:]
    assert started and sorted(started) == sorted(cleanly), launch.output[-3000:]
    assert 'process has died' not in launch.output
    return seconds

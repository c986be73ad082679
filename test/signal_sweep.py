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
Signal a process at a random moment of its life and judge how it ended (issue 18).

One :class:`Case` is one process run: an executable started as a user starts it (in its
own process group and temporary directory, on an isolated DDS domain), then one of
:data:`VARIANTS` at ``moment`` seconds after the start.  :func:`run_case` returns an
:class:`Outcome`; :func:`problems` says what is wrong with it (empty: stopped cleanly).

What a moment means is read from the process, not guessed: ``/proc/PID/status`` tells
whether the package's handlers are installed yet (SIGTERM caught: the first statement of
every installed entry point, :mod:`iscm_ros.entry_points`), and the executable's
``ready`` line on its output whether its node exists.  Before the handlers, the process
is still the Python interpreter starting (some 20 ms): a SIGINT there is the
interpreter's own KeyboardInterrupt and SIGTERM kills it (what a shell reports as 143);
a SIGINT the process inherited as ignored is dropped by the kernel until then, so the
sweep re-sends it once the handlers are in (counted in :attr:`Outcome.resent`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
import os
import random
import signal
import subprocess
import tempfile
import threading
import time
from typing import Callable, Optional, Sequence

from iscm_ros.tools.ros_env import isolated_environment, random_domain_id

#: How the process is stopped: the signals sent and whether it starts with SIGINT ignored.
VARIANTS = ('SIGINT', 'SIGTERM', 'double SIGINT', 'SIGINT ignored at start')
#: Moments are drawn uniformly from [0, MAX_MOMENT_S] seconds after the start.
MAX_MOMENT_S = 3.0
#: Longest a process may take to exit after the signal before it counts as hung [s].
EXIT_TIMEOUT_S = 60.0
#: Parallel processes of a sweep (2 cores shared: most of a run is waiting).
WORKERS = 4


@dataclass
class Executable:
    """One installed executable as a test starts it."""

    name: str
    args: Sequence[str]
    #: Runs until stopped (exit 0 once its node exists) rather than abortable (128 + n).
    runs_until_stopped: bool
    #: A line it prints once its node exists (runs_until_stopped), None for tools.
    ready: Optional[str] = None
    #: Checks of the files it leaves in its directory: name -> check(path) -> problem.
    outputs: dict[str, Callable[[str], Optional[str]]] = field(default_factory=dict)


@dataclass
class Case:
    """One run: ``executable`` stopped by ``variant`` ``moment`` s after its start."""

    executable: Executable
    variant: str
    moment: float
    second_after: float = 0.1  # double SIGINT: delay of the second signal [s]


@dataclass
class Outcome:
    """How one run ended."""

    case: Case
    returncode: Optional[int] = None
    stdout: str = ''
    stderr: str = ''
    handlers_installed: bool = False
    ready: bool = False
    exited_before_signal: bool = False
    resent: bool = False
    hung: bool = False
    left_running: bool = False
    files: dict[str, Optional[str]] = field(default_factory=dict)  # name -> problem


def signal_masks(pid: int) -> dict[str, int]:
    """Return the SigIgn and SigCgt masks of ``pid`` ({} once it is gone)."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as status:
            lines = status.read().splitlines()
    except OSError:
        return {}
    return {key: int(value, 16) for key, _, value in
            (line.partition(':\t') for line in lines) if key in ('SigIgn', 'SigCgt')}


def _caught(pid: int, signum: int) -> bool:
    return bool(signal_masks(pid).get('SigCgt', 0) >> (signum - 1) & 1)


class _Reader(threading.Thread):
    """Collect a stream's text; note when ``marker`` first appears (monotonic time)."""

    def __init__(self, stream, marker: Optional[str]) -> None:
        super().__init__(daemon=True)
        self.stream, self.marker = stream, marker
        self.text = ''
        self.marker_at: Optional[float] = None

    def run(self) -> None:
        for line in iter(self.stream.readline, ''):
            self.text += line
            if self.marker_at is None and self.marker and self.marker in line:
                self.marker_at = time.monotonic()


def _send(process: subprocess.Popen, signum: int) -> bool:
    if process.poll() is not None:
        return False
    try:
        process.send_signal(signum)
    except ProcessLookupError:
        return False
    return True


def run_case(case: Case) -> Outcome:
    """Start the executable, signal it at the case's moment, wait for it; the outcome."""
    outcome = Outcome(case)
    ignored = case.variant == 'SIGINT ignored at start'
    signum = signal.SIGTERM if case.variant == 'SIGTERM' else signal.SIGINT
    args = list(case.executable.args)
    if ignored:  # as a script's `cmd &` job starts: SIGINT ignored, inherited over exec
        args = ['sh', '-c', 'trap "" INT; exec "$@"', 'sh'] + args
    with tempfile.TemporaryDirectory(prefix='iscm-stop-') as directory:
        process = subprocess.Popen(args, cwd=directory, env=isolated_environment(
            random_domain_id()), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True, start_new_session=True)
        start = time.monotonic()
        readers = [_Reader(process.stdout, case.executable.ready),
                   _Reader(process.stderr, case.executable.ready)]
        for reader in readers:
            reader.start()
        try:
            time.sleep(max(0.0, start + case.moment - time.monotonic()))
            outcome.handlers_installed = _caught(process.pid, signal.SIGTERM)
            outcome.ready = any(r.marker_at is not None for r in readers)
            if not _send(process, signum):
                outcome.exited_before_signal = True
            elif ignored and not outcome.handlers_installed:
                # The kernel dropped it (inherited SIG_IGN): send it once the handlers are in.
                deadline = time.monotonic() + EXIT_TIMEOUT_S
                while process.poll() is None and not _caught(process.pid, signal.SIGTERM) \
                        and time.monotonic() < deadline:
                    time.sleep(0.005)
                outcome.resent = _send(process, signum)
            if case.variant == 'double SIGINT':
                time.sleep(case.second_after)
                _send(process, signal.SIGINT)
            try:
                process.wait(timeout=EXIT_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                outcome.hung = True
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
            for reader in readers:
                reader.join(timeout=10.0)
            try:  # the process group: nothing the executable started may outlive it
                os.killpg(process.pid, 0)
                outcome.left_running = True
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        outcome.returncode = process.returncode
        outcome.stdout, outcome.stderr = readers[0].text, readers[1].text
        names = sorted(os.listdir(directory))
        for name in names:
            check = case.executable.outputs.get(name)
            outcome.files[name] = (f'{name}: not an output of {case.executable.name}'
                                   if check is None else check(os.path.join(directory, name)))
        for name in case.executable.outputs:
            if name not in names and outcome.returncode == 0 and \
                    not case.executable.runs_until_stopped:
                outcome.files[name] = f'{name}: missing after exit 0'
    return outcome


def problems(outcome: Outcome) -> list[str]:
    """Return what is wrong with ``outcome`` (empty: the process stopped cleanly)."""
    case, code = outcome.case, outcome.returncode
    signum = signal.SIGTERM if case.variant == 'SIGTERM' else signal.SIGINT
    found = []
    if outcome.hung:
        found.append(f'still running {EXIT_TIMEOUT_S:g} s after the signal')
    if outcome.left_running:
        found.append('left a process of its group running')
    found += [problem for problem in outcome.files.values() if problem]
    if outcome.exited_before_signal:
        if 'Traceback' in outcome.stderr or code != 0 or case.executable.runs_until_stopped:
            found.append(f'exited by itself (status {code}) before the signal')
        return found
    if not outcome.handlers_installed and not outcome.resent:
        # The interpreter starting, before any code of the package: Python's own doing.
        if code not in (0, 1, -signum, 128 + signum):
            found.append(f'exit status {code} during interpreter start-up')
        return found
    if 'Traceback' in outcome.stderr or 'Exception ignored' in outcome.stderr:
        found.append('a traceback on stderr')
    if case.executable.runs_until_stopped and outcome.ready:
        allowed = {0}
    else:
        allowed = {0, 128 + signum}
    if code not in allowed:
        found.append(f'exit status {code}, expected {sorted(allowed)}'
                     + (' (its node existed)' if outcome.ready else ''))
    return found


def describe(outcome: Outcome, found: Sequence[str]) -> str:
    """Return one failure's report: the case, what is wrong, the end of stderr."""
    case = outcome.case
    tail = '\n    '.join(outcome.stderr.strip().splitlines()[-12:])
    return (f'{case.executable.name} {case.variant} at {case.moment:.3f} s '
            f'(handlers {"in" if outcome.handlers_installed else "not yet in"}, node '
            f'{"ready" if outcome.ready else "not ready"}): {"; ".join(found)}; status '
            f'{outcome.returncode}\n    {tail}')


def moments(seed: int, count: int) -> list[float]:
    """Return ``count`` moments in [0, MAX_MOMENT_S] drawn from ``seed``."""
    chooser = random.Random(seed)
    return [round(chooser.uniform(0.0, MAX_MOMENT_S), 3) for _ in range(count)]


def sweep(executable: Executable, seed: int, count: int,
          variants: Sequence[str] = VARIANTS, workers: int = WORKERS) -> list[Outcome]:
    """Run ``count`` seeded moments of every variant of ``executable``, ``workers`` at once."""
    chooser = random.Random(seed)
    cases = [Case(executable, variant, moment, round(chooser.uniform(0.0, 0.3), 3))
             for variant in variants for moment in moments(chooser.randrange(2**32), count)]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run_case, cases))

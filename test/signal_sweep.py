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

A launch file is swept the same way (``ros2 launch`` is the process signalled), with its
moments counted from when it has started every process of the file
(:attr:`Executable.started`): a SIGINT while ros2 launch is still spawning them meets
upstream launch's own races (a KeyboardInterrupt in its asyncio child watcher that hangs
it; a process spawned after the shutdown began and never stopped), not the package's.
Upstream launch also hangs or dies (status -2) on a second SIGINT soon after the first:
for that variant only the package's processes are judged (each one launch told to stop
must have finished cleanly), not launch's own end.  A child caught in its interpreter's
start-up at the signal (before the package's handlers) is Python's doing, not the
package's (counted in :attr:`Outcome.children_starting`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
import os
import random
import re
import signal
import subprocess
import tempfile
import threading
import time
from typing import Callable, Optional, Sequence

from iscm_ros.tools.ros_env import isolated_environment, random_domain_id

#: How the process is stopped: the signals sent and whether it starts with SIGINT ignored.
VARIANTS = ('SIGINT', 'SIGTERM', 'double SIGINT', 'SIGINT ignored at start')
#: What a user does to a ``ros2 launch``: Ctrl-C (SIGINT to its process group: launch and
#: every child at once, then launch's own SIGINT to each child), SIGINT to launch alone,
#: and Ctrl-C twice.  (Upstream ros2 launch has no SIGTERM handler, a SIGTERM kills it and
#: orphans its children, and it keeps a SIGINT it inherited as ignored: not swept.)
LAUNCH_VARIANTS = ('Ctrl-C', 'SIGINT', 'double SIGINT')
#: Moments are drawn uniformly from [0, MAX_MOMENT_S] seconds after the start.
MAX_MOMENT_S = 3.0
#: Longest a process may take to exit after the signal before it counts as hung [s].
EXIT_TIMEOUT_S = 60.0
#: Parallel processes of a sweep (2 cores shared: most of a run is waiting).
WORKERS = 8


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
    #: The ways it is stopped (a subset of VARIANTS and LAUNCH_VARIANTS).
    variants: Sequence[str] = VARIANTS
    #: Environment variables set for it on top of the isolated one.
    env: dict[str, str] = field(default_factory=dict)
    #: (line, count): the moments count from the ``count``-th ``line`` on its output (a
    #: launch's "process started"), its handlers in from then; None: from its start, its
    #: handlers read from /proc (SIGTERM caught: the entry points install them first).
    started: Optional[tuple[str, int]] = None
    #: A further check of the outcome (e.g. launch's "finished cleanly"): -> problems.
    check: Optional[Callable[['Outcome'], list[str]]] = None
    #: Variants where the process signalled is upstream code (ros2 launch) whose own end
    #: is not judged: only ``check``, on the package's processes it stopped.
    upstream_variants: Sequence[str] = ()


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
    #: Children (pids) that were still in their interpreter's start-up at the signal.
    children_starting: list[int] = field(default_factory=list)
    #: Why the moments' origin (Executable.started) was never reached, if it was not.
    not_started: Optional[str] = None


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


def group_members(pgid: int) -> list[int]:
    """Return the pids of process group ``pgid`` (from /proc)."""
    members = []
    for name in os.listdir('/proc'):
        if name.isdigit():
            try:
                with open(f'/proc/{name}/stat', encoding='ascii', errors='replace') as stat:
                    fields = stat.read().rpartition(')')[2].split()
            except OSError:
                continue
            if int(fields[2]) == pgid:
                members.append(int(name))
    return members


def _children_starting(pgid: int) -> list[int]:
    """Return the members of ``pgid`` but its leader that have no SIGTERM handler yet."""
    return [pid for pid in group_members(pgid) if pid != pgid and not _caught(pid, signal.SIGTERM)]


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


def _signum(variant: str) -> int:
    return signal.SIGTERM if variant == 'SIGTERM' else signal.SIGINT


def _wait_started(case: Case, process: subprocess.Popen,
                  readers: Sequence['_Reader']) -> Optional[str]:
    """Wait for the case's start line(s); return what went wrong (None: started)."""
    line, count = case.executable.started
    deadline = time.monotonic() + EXIT_TIMEOUT_S
    while sum(reader.text.count(line) for reader in readers) < count:
        if process.poll() is not None or time.monotonic() > deadline:
            return f'{line!r} {count} time(s) never on its output'
        time.sleep(0.005)
    return None


def _signal(case: Case, process: subprocess.Popen, outcome: Outcome,
            readers: Sequence['_Reader']) -> None:
    """Send the case's signal(s) to ``process``; record what the moment was."""
    ignored = case.variant == 'SIGINT ignored at start'
    signum = _signum(case.variant)
    outcome.handlers_installed = (case.executable.started is not None
                                  or _caught(process.pid, signal.SIGTERM))
    outcome.ready = any(r.marker_at is not None for r in readers)
    if case.executable.started is not None:
        outcome.children_starting = _children_starting(process.pid)
    if case.variant == 'Ctrl-C':
        try:
            os.killpg(process.pid, signal.SIGINT)
        except ProcessLookupError:
            outcome.exited_before_signal = True
        return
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


def _default_signals() -> None:
    """
    Start the child with SIGINT and SIGTERM at their defaults, as a terminal starts it.

    The test run itself may have inherited SIGINT ignored (a CI job started with ``&``);
    the 'SIGINT ignored at start' variant ignores it again in the child, on purpose.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def run_case(case: Case) -> Outcome:
    """Start the executable, signal it at the case's moment, wait for it; the outcome."""
    outcome = Outcome(case)
    args = list(case.executable.args)
    if case.variant == 'SIGINT ignored at start':  # as a script's `cmd &` job starts:
        args = ['sh', '-c', 'trap "" INT; exec "$@"', 'sh'] + args  # inherited over exec
    env = isolated_environment(random_domain_id())
    env.update(case.executable.env)
    with tempfile.TemporaryDirectory(prefix='iscm-stop-') as directory:
        process = subprocess.Popen(args, cwd=directory, env=env, stdin=subprocess.DEVNULL,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   start_new_session=True, preexec_fn=_default_signals)
        start = time.monotonic()
        readers = [_Reader(process.stdout, case.executable.ready),
                   _Reader(process.stderr, case.executable.ready)]
        for reader in readers:
            reader.start()
        try:
            if case.executable.started is not None:
                outcome.not_started = _wait_started(case, process, readers)
                start = time.monotonic()
            time.sleep(max(0.0, start + case.moment - time.monotonic()))
            _signal(case, process, outcome, readers)
            try:
                process.wait(timeout=EXIT_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                outcome.hung = True
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
            # The process group: nothing the executable started may outlive it.
            deadline = time.monotonic() + 5.0
            while group_members(process.pid) and time.monotonic() < deadline:
                time.sleep(0.05)  # a child of ros2 launch may still be exiting
            try:
                os.killpg(process.pid, 0)
                outcome.left_running = True
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            for reader in readers:
                reader.join(timeout=10.0)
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
    signum = _signum(case.variant)
    found = []
    if case.variant in case.executable.upstream_variants:
        return [outcome.not_started] if outcome.not_started else case.executable.check(outcome)
    if outcome.hung:
        found.append(f'still running {EXIT_TIMEOUT_S:g} s after the signal')
    if outcome.left_running:
        found.append('left a process of its group running')
    found += [problem for problem in outcome.files.values() if problem]
    if outcome.not_started:
        found.append(outcome.not_started)
    if outcome.exited_before_signal:
        if 'Traceback' in outcome.stderr or code != 0 or case.executable.runs_until_stopped:
            found.append(f'exited by itself (status {code}) before the signal')
        return found
    if not outcome.handlers_installed and not outcome.resent:
        # The interpreter starting, before any code of the package: Python's own doing.
        if code not in (0, 1, -signum, 128 + signum):
            found.append(f'exit status {code} during interpreter start-up')
        return found
    if case.executable.check is not None:
        found += case.executable.check(outcome)
    elif 'Traceback' in outcome.stderr or 'Exception ignored' in outcome.stderr:
        found.append('a traceback on stderr')
    # An executable that runs until stopped exits 0 on a stop at any moment after its
    # handlers are in (before its node exists too: ros2 launch calls anything else a death).
    allowed = {0} if case.executable.runs_until_stopped else {0, 128 + signum}
    if code not in allowed:
        found.append(f'exit status {code}, expected {sorted(allowed)}'
                     + (' (its node existed)' if outcome.ready else ''))
    return found


_STARTED = re.compile(r'\[(\S+)\]: process started with pid \[(\d+)\]')
_CLEAN = re.compile(r'process has finished cleanly \[pid (\d+)\]')
_SIGNALLED = re.compile(r"\[(\S+)\]: sending signal '\w+' to process")


def launch_problems(outcome: Outcome) -> list[str]:
    """
    Return what is wrong with a ``ros2 launch`` run: a child not "finished cleanly".

    A child still in its interpreter's start-up at the signal (no handler of the package
    yet) is Python's to end, and is not judged.
    """
    text = outcome.stdout + outcome.stderr
    clean = {int(pid) for pid in _CLEAN.findall(text)}
    signalled = set(_SIGNALLED.findall(text))
    upstream = outcome.case.variant in outcome.case.executable.upstream_variants
    found = []
    for name, pid in _STARTED.findall(text):
        if upstream and name not in signalled:
            continue  # ros2 launch hung or died before it told this child to stop
        if int(pid) not in clean and int(pid) not in outcome.children_starting:
            found.append(f'{name} (pid {pid}) did not finish cleanly')
    if not outcome.children_starting and ('Traceback' in text or 'Exception ignored' in text):
        found.append('a traceback in the output')
    return found


def describe(outcome: Outcome, found: Sequence[str]) -> str:
    """Return one failure's report: the case, what is wrong, the end of stderr."""
    case = outcome.case
    text = outcome.stderr if case.executable.check is None else outcome.stdout + outcome.stderr
    tail = '\n    '.join(text.strip().splitlines()[-12:])
    return (f'{case.executable.name} {case.variant} at {case.moment:.3f} s '
            f'(handlers {"in" if outcome.handlers_installed else "not yet in"}, node '
            f'{"ready" if outcome.ready else "not ready"}): {"; ".join(found)}; status '
            f'{outcome.returncode}\n    {tail}')


def moments(seed: int, count: int) -> list[float]:
    """Return ``count`` moments in [0, MAX_MOMENT_S] drawn from ``seed``."""
    chooser = random.Random(seed)
    return [round(chooser.uniform(0.0, MAX_MOMENT_S), 3) for _ in range(count)]


def cases(executables: Sequence[Executable], seed: int, count: int) -> list[Case]:
    """Return ``count`` seeded moments of every variant of every one of ``executables``."""
    chooser = random.Random(seed)
    return [Case(executable, variant, moment, round(chooser.uniform(0.0, 0.3), 3))
            for executable in executables for variant in executable.variants
            for moment in moments(chooser.randrange(2**32), count)]


def sweep(all_cases: Sequence[Case], workers: int = WORKERS) -> list[Outcome]:
    """Run ``all_cases``, ``workers`` processes at once (longest moments first)."""
    order = sorted(range(len(all_cases)), key=lambda i: -all_cases[i].moment)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        done = dict(zip(order, pool.map(run_case, [all_cases[i] for i in order])))
    return [done[i] for i in range(len(all_cases))]

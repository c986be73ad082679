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
The one shutdown path of every installed executable: SIGINT and SIGTERM are a stop request.

:data:`STOP` is the process's request.  Its handler, installed for both signals whatever
disposition the process inherited (a job started with ``&`` from a script starts with
SIGINT ignored), never interrupts ROS code: it records the first signal, and the code
looks at :attr:`StopRequest.requested` between two steps of its work (a spin slice, a
replayed row).  A second signal while the first is handled changes nothing.  So a node's
callbacks always finish, the node is destroyed before its context is shut down, and
nothing is published on a context that is gone.

Before a node exists there is nothing to finish: :meth:`StopRequest.checkpoint` raises
:class:`Interrupted` if a stop was requested, and :func:`launch` ends the process with
128 + the signal number (130 for SIGINT, 143 for SIGTERM), as a shell reports a job the
signal killed, without a traceback.  Tools that compute a result (a sweep, a URDF, a
benchmark) run *abortable*: the handler raises :class:`Interrupted` at once (just after
the import in progress, if any: an extension module would turn it into an ImportError;
again after a finaliser that swallowed it), their
``finally`` blocks clean up (an output file is written under a temporary name and
renamed when complete, :func:`~iscm_ros.tools.cli.atomic_output`), and they end the
same way.  :meth:`StopRequest.deferred` shields a cleanup from that exception.

ROS-free, and cheap to import: :mod:`iscm_ros.entry_points` installs it before anything
heavy is imported.
"""

from __future__ import annotations

from contextlib import contextmanager
import importlib
import signal
import sys
import time
from typing import Any, Iterator, Optional

#: The signals that stop a process.
SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: Longest sleep [s] of :meth:`StopRequest.sleep` between two looks at the request.
POLL_S = 0.05
#: An abortable process interrupted inside an import is interrupted again this soon [s].
RETRY_S = 0.01


def _importing(frame: Any) -> bool:
    """Tell whether ``frame`` runs inside an import (importlib's frames are on its stack)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith('<frozen importlib'):
            return True
        frame = frame.f_back
    return False


class Interrupted(KeyboardInterrupt):
    """A stop request ending a process that has nothing to finish (exit 128 + signal)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_status(self) -> int:
        """Return the status a shell reports for a job ended by this signal."""
        return 128 + self.signum


class StopRequest:
    """SIGINT/SIGTERM recorded as a request to stop; see the module docstring."""

    def __init__(self) -> None:
        self.signum: Optional[int] = None
        self._abortable = False
        self._shielded = 0
        self._raised = False
        self._depth = 0

    @property
    def requested(self) -> bool:
        """Return whether a stop signal has arrived."""
        return self.signum is not None

    def done(self) -> bool:
        """Return :attr:`requested` (a stop condition in the way of a Future's ``done``)."""
        return self.requested

    def _handle(self, signum: int, frame: Any) -> None:
        if self.signum is None:
            self.signum = signum
        self._interrupt(frame)

    def _interrupt(self, frame: Any) -> None:
        """Raise :class:`Interrupted` in an abortable process unless that is unsafe now."""
        if not self._abortable or self._shielded or self._raised or self.signum is None:
            return
        if _importing(frame):
            # An extension module's init turns an exception into an ImportError with a
            # traceback: try again just after the import.
            signal.setitimer(signal.ITIMER_REAL, RETRY_S)
            return
        self.checkpoint()

    def _retry(self, signum: int, frame: Any) -> None:
        self._interrupt(frame)

    def _unraisable(self, unraisable: Any) -> None:
        if isinstance(unraisable.exc_value, Interrupted):
            # Raised inside a finaliser, which swallows it: deliver it again afterwards.
            self._raised = False
            signal.setitimer(signal.ITIMER_REAL, RETRY_S)
        else:
            sys.__unraisablehook__(unraisable)

    def checkpoint(self) -> None:
        """Raise :class:`Interrupted` once if a stop was requested (nothing to finish yet)."""
        if self.signum is not None and not self._raised:
            self._raised = True
            raise Interrupted(self.signum)

    def install(self, abortable: bool = False) -> None:
        """Handle SIGINT and SIGTERM from now on; ``abortable``: raise at once on a signal."""
        self._abortable = abortable
        for signum in SIGNALS:
            signal.signal(signum, self._handle)
        if abortable:
            signal.signal(signal.SIGALRM, self._retry)
            sys.unraisablehook = self._unraisable

    def for_process(self) -> None:
        """Keep the handlers and the request for the rest of the process (see :func:`launch`)."""
        self._depth += 1

    @contextmanager
    def handling(self, abortable: bool = False) -> Iterator[StopRequest]:
        """
        Handle the signals inside the block and restore the previous handlers after it.

        The outermost block starts with no request; an inner one (a ``main`` that
        :func:`launch` started) keeps what arrived before it, and the mode it found.
        """
        previous = {signum: signal.getsignal(signum) for signum in SIGNALS}
        if self._depth == 0:
            self.signum, self._raised, self._shielded = None, False, 0
            self.install(abortable)
        else:
            self.install(self._abortable)
        self._depth += 1
        try:
            yield self
        finally:
            self._depth -= 1
            for signum, handler in previous.items():
                if handler is not None:
                    signal.signal(signum, handler)

    @contextmanager
    def deferred(self) -> Iterator[None]:
        """Let no signal interrupt the block (a cleanup); an abortable process stops after it."""
        self._shielded += 1
        try:
            yield
        finally:
            self._shielded -= 1
        if self._abortable and not self._shielded:
            self.checkpoint()

    def sleep(self, seconds: float) -> bool:
        """Sleep ``seconds`` unless a stop is requested first; return whether none was."""
        deadline = time.monotonic() + seconds
        while not self.requested:
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return True
            time.sleep(min(POLL_S, remaining))
        return False


#: The stop request of this process (signal handlers are per process).
STOP = StopRequest()


def launch(module: str, abortable: bool = False) -> int:
    """
    Run ``module.main()`` as an installed executable: the signals handled before its import.

    ``abortable``: a tool with nothing to finish (see the module docstring).  Returns the
    exit status: ``main``'s, or 128 + the signal number when it stopped before a node
    existed.  A signal after that (the process exiting) is ignored.
    """
    STOP.install()
    STOP.for_process()
    try:
        try:
            main = importlib.import_module(module).main
            STOP.checkpoint()
            if abortable:
                STOP.install(abortable)
                STOP.checkpoint()
            return int(main() or 0)
        finally:
            STOP.install(abortable=False)  # from here a signal is only recorded
    except Interrupted as interrupted:
        return interrupted.exit_status
    except KeyboardInterrupt:  # raised by a library's own handler
        return 128 + (STOP.signum or signal.SIGINT)
    finally:
        # Python's finalisation puts back SIG_DFL for every signal with a Python handler,
        # so a late signal would kill the exiting process; it has nothing left to stop.
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        for signum in SIGNALS:
            signal.signal(signum, signal.SIG_IGN)

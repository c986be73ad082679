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
:class:`Interrupted` if a stop was requested, and :func:`launch` ends the process without
a traceback.  An executable that runs until stopped (a node, iscm-replay, iscm-monitor)
exits 0 then too: a stop is what it waits for, and ``ros2 launch`` reports any other
status as "process has died" (a Ctrl-C while a launch is still starting its nodes).
Tools that compute a result (a sweep, a URDF, a benchmark) run *abortable*: the handler
raises :class:`Interrupted` at once (just after the import in progress, if any: an
extension module would turn it into an ImportError; again after a finaliser that
swallowed it), their ``finally`` blocks clean up (an output file is written under a
temporary name and renamed when complete, :func:`~iscm_ros.tools.cli.atomic_output`),
and they exit with 128 + the signal number (130 for SIGINT, 143 for SIGTERM), as a shell
reports a job the signal killed.  :meth:`StopRequest.deferred` shields a cleanup from
that exception.

:func:`ros_session` is the one place a process's ROS context begins and ends: rclpy
initialised *without* its own signal handlers (they shut the context down from the signal,
under a loop that is still publishing), and on leaving, whatever the cause, the executors
shut down, then the nodes destroyed, then the context shut down, shielded from signals.
Nothing else in the package shuts a context down, so no code can publish on a context that
is gone: a loop ends by looking at :data:`STOP`, and only then is the context ended.

ROS-free and cheap to import (:func:`ros_session` drives the rclpy its caller hands it):
:mod:`iscm_ros.entry_points` installs the handlers before anything heavy is imported.
"""

from __future__ import annotations

from contextlib import contextmanager
import importlib
import signal
import sys
import time
from typing import Any, Iterator, Optional, Sequence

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


class RosSession:
    """What :func:`ros_session` tears down: its context, and the executors and nodes added."""

    def __init__(self, rclpy: Any, context: Any) -> None:
        self._rclpy = rclpy
        self.context = context
        self._executors: list[Any] = []
        self._nodes: list[Any] = []

    def add_node(self, node: Any) -> Any:
        """Destroy ``node`` when the session ends (after the executors); return it."""
        self._nodes.append(node)
        return node

    def add_executor(self, executor: Any) -> Any:
        """Shut ``executor`` down when the session ends (before the nodes); return it."""
        self._executors.append(executor)
        return executor

    def close(self) -> None:
        """Shut the executors down, destroy the nodes, shut the context down: in that order."""
        for executor in reversed(self._executors):
            executor.shutdown(timeout_sec=1.0)
        for node in reversed(self._nodes):
            node.destroy_node()
        self._executors.clear()
        self._nodes.clear()
        self._rclpy.try_shutdown(context=self.context)


@contextmanager
def ros_session(rclpy: Any, args: Optional[Sequence[str]] = None,
                context: Any = None) -> Iterator[RosSession]:
    """
    Initialise ``rclpy`` (``args``, ``context``: rclpy.init's) without its signal handlers.

    The block's end (its normal end, a stop request, an error) closes the session
    (:meth:`RosSession.close`) with signals deferred; see the module docstring.  An
    rclpy.init refusal (RCLError) propagates and leaves nothing to close.  The caller
    hands its rclpy in: this module imports no ROS (the offline tools use it too).
    """
    rclpy.init(args=None if args is None else list(args), context=context,
               signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    session = RosSession(rclpy, context)
    try:
        yield session
    finally:
        with STOP.deferred():
            session.close()


def launch(module: str, abortable: bool = False) -> int:
    """
    Run ``module.main()`` as an installed executable: the signals handled before its import.

    ``abortable``: a tool with nothing to finish (see the module docstring).  Returns the
    exit status: ``main``'s; when a stop ended it early (:class:`Interrupted`), 128 + the
    signal number for an abortable tool, 0 for the others.  A signal after that (the
    process exiting) is ignored.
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
        return interrupted.exit_status if abortable else 0
    except KeyboardInterrupt:  # raised by a library's own handler
        return 128 + (STOP.signum or signal.SIGINT) if abortable else 0
    finally:
        # Python's finalisation puts back SIG_DFL for every signal with a Python handler,
        # so a late signal would kill the exiting process; it has nothing left to stop.
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        for signum in SIGNALS:
            signal.signal(signum, signal.SIG_IGN)

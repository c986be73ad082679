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
Process plumbing for the package's nodes: start-up, executor, signals, teardown.

:func:`run` is a node's whole ``main``: bad start-up input ends the process with one
FATAL line and status 1, SIGINT/SIGTERM with a clean teardown and status 0 (through the
process's one stop request, :data:`~iscm_ros.node.shutdown.STOP`: a signal ends the spin
loop between two callbacks, and the node is destroyed before the context is shut down).
"""

from __future__ import annotations

from contextlib import contextmanager, ExitStack
import re
import sys
from typing import Any, Callable, Iterator, Mapping, Optional, Union

from iscm_ros.interface import AUTO_EXECUTOR, EVENTS_EXECUTOR
from iscm_ros.node.shutdown import ros_session, STOP, StopRequest
from iscm_ros.node.tick_loop import TickLoop
from iscm_ros.parameters import check_ros_arguments, ConfigError, ParameterSpec
from iscm_ros.parameters.node_wide import resolve_executor
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.logging import get_logger_level, LoggingSeverity, set_logger_level
from rclpy.node import Node
from rclpy.task import Future

RCLError = _rclpy.RCLError
#: Longest wait [s] before a signal is noticed while no callback runs (e.g. no /clock yet).
SPIN_SLICE = 0.2
#: The source locations rcl appends to its errors (', at /project/src/parse.c:350').
_RCL_LOCATION = re.compile(r', at \S+:\d+')


def make_executor(name: str) -> Executor:
    """Return the executor named ``name`` (one of :data:`~iscm_ros.interface.EXECUTORS`)."""
    if name == EVENTS_EXECUTOR:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def node_executor(node: Node) -> Executor:
    """
    Return the executor of ``node``'s ``executor`` parameter, ``auto`` resolved once.

    ``auto`` (:func:`~iscm_ros.parameters.node_wide.resolve_executor`) asks the node
    whether it subscribes to an input topic in its mode or to /clock (``node.has_inputs``;
    executor, mode and use_sim_time are read-only, so the answer holds for the process)
    and logs its choice.
    """
    requested = node.get_parameter('executor').value
    name = resolve_executor(requested, node.has_inputs)
    if requested == AUTO_EXECUTOR:
        reason = ('subscribes to input topics: bounded under a flood' if node.has_inputs
                  else 'publish-only')
        node.get_logger().info(f'executor auto: {name} ({reason})')
    return make_executor(name)


def spin_until_shutdown(executor: Executor, stop: Union[Future, StopRequest],
                        tick_loop: Optional[TickLoop] = None) -> None:
    """
    Spin until ``stop`` is done or the context shuts down, running ``tick_loop``'s timers.

    rclpy 7.1's EventsExecutor.spin() and its unbounded spin_until_future_complete() run
    no timer and busy-spin, and each bounded spin_until_future_complete() leaves 24 B
    behind (the SingleThreadedExecutor's ~500 B: a done-callback on ``stop`` per call);
    spin_once() with a timeout leaks nothing and lets a signal end the loop within
    :data:`SPIN_SLICE` (docs/performance.md "Long runs").  Each wait ends at the next deadline
    of ``tick_loop`` at the latest, whose due timers run between two ``spin_once``.
    """
    while not stop.done() and rclpy.ok():
        timeout = SPIN_SLICE
        if tick_loop is not None:
            next_due = tick_loop.run_due()
            if next_due is not None:
                timeout = min(timeout, next_due)
        executor.spin_once(timeout_sec=timeout)


@contextmanager
def _quiet_rcl() -> Iterator[None]:
    """Keep rcl's own log line on an rclpy.init refusal quiet (the caller's line says it)."""
    level = get_logger_level('rcl')
    set_logger_level('rcl', LoggingSeverity.FATAL)
    try:
        yield
    finally:
        if get_logger_level('rcl') == LoggingSeverity.FATAL:  # not set by --log-level
            set_logger_level('rcl', level)


def _one_line(error: Exception) -> str:
    return ' '.join(_RCL_LOCATION.sub('', str(error)).split())


def run(node_factory: Callable[..., Node], specs: Mapping[str, ParameterSpec],
        logger_name: str, args: Optional[list[str]] = None) -> int:
    """
    Run one node until SIGINT/SIGTERM: 0 on a clean shutdown, 1 on bad start-up input.

    The node validates its parameters once, in ``node_factory``, on the values rcl
    resolved; before rcl, :func:`~iscm_ros.parameters.check_ros_arguments` checks only
    what rcl would refuse without a reason or drop without a word.  The executor is
    the one the node's ``executor`` parameter names (:func:`node_executor`; the node says
    whether it has inputs, ``node.has_inputs``).  ``node_factory(tick_loop=...)``
    gets the loop's :class:`~iscm_ros.node.tick_loop.TickLoop` for its wall-clock ticks.
    """
    with STOP.handling():
        return _run(node_factory, specs, rclpy.logging.get_logger(logger_name), args)


def _run(node_factory: Callable[..., Node], specs: Mapping[str, ParameterSpec],
         logger: Any, args: Optional[list[str]]) -> int:
    with ExitStack() as stack:
        try:
            check_ros_arguments(sys.argv if args is None else args, specs)
            with _quiet_rcl():
                session = stack.enter_context(ros_session(rclpy, args))
        except (ConfigError, RCLError) as error:
            logger.fatal(f'cannot start: {_one_line(error)}')
            return 1
        # Leaving the block ends the session: executor, node, context, in that order (a
        # further signal, e.g. the second Ctrl-C under ros2 launch, is only recorded).
        tick_loop = TickLoop()
        try:
            STOP.checkpoint()  # stopped before the node exists: nothing to finish
            node = session.add_node(node_factory(tick_loop=tick_loop))
            executor = session.add_executor(node_executor(node))
            executor.add_node(node)
            spin_until_shutdown(executor, STOP, tick_loop)
        except (ConfigError, ParameterException) as error:
            logger.fatal(f'invalid parameters: {_one_line(error)}')
            return 1
        except ExternalShutdownException:
            pass
    return 0

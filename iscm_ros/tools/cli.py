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
What every ``iscm-*`` command line shares: one-line errors, exit codes, CSV rows, plots.

Bad input is one ``<prog>: error: ...`` line on stderr and exit status 2
(:class:`UsageError`), a runtime failure the same line and status 1
(:class:`ToolFailure`).  :class:`OneLineParser` turns argparse's errors into
:class:`UsageError`.  ROS-free.
"""

from __future__ import annotations

import argparse
from contextlib import contextmanager
import importlib
import os
import sys
from typing import Any, Callable, Iterator, NoReturn, Optional, Sequence

from iscm_ros.node.shutdown import STOP
import numpy as np
from numpy.typing import NDArray

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2


class UsageError(Exception):
    """Bad command-line input, parameter file or recording: one line, exit status 2."""


class ToolFailure(Exception):
    """A runtime failure (solver, missing dependency): one line, exit status 1."""


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors raise :class:`UsageError` (one line, no usage)."""

    def error(self, message: str) -> NoReturn:
        """Raise :class:`UsageError` instead of printing usage and exiting."""
        raise UsageError(message)


def figures_module(name: str, needs: str = '--plot needs matplotlib') -> Any:
    """
    Import the plotting module ``iscm_ros.tools.<name>`` (and Matplotlib) on demand.

    A missing dependency is a :class:`ToolFailure`: ``needs`` and the ImportError's text.
    """
    try:
        return importlib.import_module(f'iscm_ros.tools.{name}')
    except ImportError as error:
        raise ToolFailure(f'{needs} ({error})') from None


def one_line(error: Exception) -> str:
    """Return the message of ``error`` on a single line."""
    return ' '.join(str(error).split())


def run_command(prog: str, parser: argparse.ArgumentParser,
                run: Callable[[argparse.Namespace], int],
                argv: Optional[Sequence[str]] = None) -> int:
    """Parse ``argv`` and ``run`` it; report UsageError (2) and ToolFailure (1) on one line."""
    try:
        return run(parser.parse_args(argv))
    except UsageError as error:
        print(f'{prog}: error: {one_line(error)}', file=sys.stderr)
        return EXIT_USAGE
    except ToolFailure as error:
        print(f'{prog}: error: {one_line(error)}', file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:
        # stdout closed early (e.g. piped into head): not an error of ours.
        sys.stdout = open(os.devnull, 'w', encoding='utf-8')
        return EXIT_FAILURE


@contextmanager
def atomic_output(path: str) -> Iterator[str]:
    """
    Yield a temporary path next to ``path``; rename it to ``path`` when the block succeeds.

    An interrupted or failed write (Ctrl-C, a full disk) leaves no half-written ``path``
    and no temporary file: ``path`` is the complete output or what it was before.  The
    temporary name keeps the extension (matplotlib picks the format by it).  A path that
    is not a regular file (``/dev/stdout``, a FIFO) is written directly.
    """
    if os.path.exists(path) and not os.path.isfile(path):
        yield path
        return
    directory, name = os.path.split(path)
    stem, extension = os.path.splitext(name)
    partial = os.path.join(directory, f'.{stem}.partial-{os.getpid()}{extension}')
    try:
        yield partial
        os.replace(partial, path)
    finally:
        with STOP.deferred():  # a signal now cannot leave the temporary file behind
            if os.path.lexists(partial):
                os.unlink(partial)


def write_output(write: Callable[[str], None], path: str) -> None:
    """
    Run ``write(a temporary path)`` and rename the file to ``path`` (:func:`atomic_output`).

    An OSError becomes a :class:`UsageError` naming ``path``.
    """
    try:
        with atomic_output(path) as partial:
            write(partial)
    except OSError as error:
        raise UsageError(f'cannot write {path!r}: {error.strerror or error}') from None


def write_csv_rows(path: str, header: str,
                   columns: Sequence[NDArray[np.float64]]) -> None:
    """Write a CSV file: ``header``, then one row per sample, floats at full precision."""
    with open(path, 'w', encoding='utf-8', newline='') as stream:
        stream.write(header + '\n')
        for row in zip(*(np.asarray(column).tolist() for column in columns)):
            stream.write(','.join(repr(float(value)) for value in row) + '\n')


def value_ranges(values: dict[str, NDArray[np.float64]], fields: Sequence[str],
                 where: NDArray[np.float64], where_name: str) -> dict[str, dict[str, float]]:
    """
    Return each field's extremes and where the sweep reaches them (a JSON summary's ranges).

    ``{field: {'min', 'min_<where_name>', 'max', 'max_<where_name>'}}``: the first
    sample of the smallest and of the largest value, with ``where`` (time, wheel travel)
    there.
    """
    ranges = {}
    for name in fields:
        column = values[name]
        low, high = int(np.argmin(column)), int(np.argmax(column))
        ranges[name] = {'min': float(column[low]), f'min_{where_name}': float(where[low]),
                        'max': float(column[high]), f'max_{where_name}': float(where[high])}
    return ranges

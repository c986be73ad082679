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
The traced node's heap: a reporter thread inside the node process, its reader outside.

The heap cannot be read from outside a process, and the node itself stays unchanged: the
soak starts it with ``-X tracemalloc`` through :func:`node_with_heap_reports`, whose
:class:`HeapReporter` thread appends ``monotonic_ns traced_bytes tracemalloc_bytes`` lines
to the file :data:`HEAP_REPORT_ENV` names; the soak reads them with
:class:`HeapReportReader`.  :data:`SNAPSHOT_SIGNAL` asks the node for a tracemalloc
snapshot: the first is the reference, the second is compared with it (the top growth).
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import threading
import time
import tracemalloc
from typing import Any, Optional

from iscm_ros.tools.bench.soak.targets import ISCM_TARGET, SoakTarget

#: Environment of the traced node process: where it appends its heap samples, how often.
HEAP_REPORT_ENV = 'ISCM_SOAK_HEAP_REPORT'
HEAP_PERIOD_ENV = 'ISCM_SOAK_HEAP_PERIOD'
#: Signal asking the traced node for a tracemalloc snapshot (the first: the reference).
SNAPSHOT_SIGNAL = signal.SIGUSR1


# --- inside the traced node process ---------------------------------------------------------
class HeapReporter(threading.Thread):
    """Appends ``monotonic_ns traced_bytes tracemalloc_bytes`` lines; answers snapshots."""

    def __init__(self, path: str, period: float, top: int = 15) -> None:
        super().__init__(name='iscm-soak-heap', daemon=True)
        self._path = path
        self._period = period
        self._top = top
        self._snapshot_requested = threading.Event()
        self._reference: Optional[tracemalloc.Snapshot] = None

    def request_snapshot(self, signum: int = 0, frame: Any = None) -> None:
        """Signal handler: take a snapshot at the next sample."""
        self._snapshot_requested.set()

    def run(self) -> None:
        """Sample until the process ends."""
        with open(self._path, 'a', encoding='ascii') as stream:
            while True:
                if self._snapshot_requested.wait(self._period):
                    self._snapshot_requested.clear()
                    self._snapshot()
                traced, _ = tracemalloc.get_traced_memory()
                stream.write(f'{time.monotonic_ns()} {traced} '
                             f'{tracemalloc.get_tracemalloc_memory()}\n')
                stream.flush()

    def _snapshot(self) -> None:
        # The snapshots' own objects are traced too: leave this module and tracemalloc out.
        snapshot = tracemalloc.take_snapshot().filter_traces((
            tracemalloc.Filter(False, tracemalloc.__file__),
            tracemalloc.Filter(False, __file__)))
        if self._reference is None:
            self._reference = snapshot
            open(self._path + '.reference', 'w').close()  # its own objects are in the heap now
            return
        # By source line; with -X tracemalloc=N > 1, by the whole call stack to it.
        key = 'traceback' if tracemalloc.get_traceback_limit() > 1 else 'lineno'
        growth = [{'where': ' <- '.join(str(frame) for frame in reversed(stat.traceback)),
                   'size_diff': stat.size_diff, 'count_diff': stat.count_diff,
                   'size': stat.size}
                  for stat in snapshot.compare_to(self._reference, key)[:self._top]]
        with open(self._path + '.top.part', 'w', encoding='utf-8') as stream:
            json.dump(growth, stream)
        os.replace(self._path + '.top.part', self._path + '.top')  # seen whole or not at all


def node_with_heap_reports(node_module: str = ISCM_TARGET.node_module) -> int:
    """Run ``node_module.main`` (arguments from ``sys.argv``) with a :class:`HeapReporter`."""
    if not tracemalloc.is_tracing():
        tracemalloc.start()
    reporter = HeapReporter(os.environ[HEAP_REPORT_ENV],
                            float(os.environ.get(HEAP_PERIOD_ENV, '1.0')))
    signal.signal(SNAPSHOT_SIGNAL, reporter.request_snapshot)
    reporter.start()
    return importlib.import_module(node_module).main()


def traced_node_command(frames: int = 1, target: SoakTarget = ISCM_TARGET) -> list[str]:
    """Return the command of ``target``'s node traced by tracemalloc (``frames`` deep)."""
    return [sys.executable, '-X', f'tracemalloc={frames}', '-c',
            f'import sys; from {__name__} import node_with_heap_reports; '
            f'sys.exit(node_with_heap_reports({target.node_module!r}))']


# --- in the soak's process ------------------------------------------------------------------
class HeapReportReader:
    """Reads the newest complete line of a :class:`HeapReporter` file."""

    def __init__(self, path: str) -> None:
        self._path = path
        self._offset = 0
        self.latest: Optional[tuple[int, int]] = None  # (traced bytes, tracemalloc bytes)

    def poll(self) -> Optional[tuple[int, int]]:
        """Return the newest (traced bytes, tracemalloc's own bytes), None before any."""
        try:
            with open(self._path, encoding='ascii') as stream:
                stream.seek(self._offset)
                text = stream.read()
        except FileNotFoundError:
            return self.latest
        complete = text[:text.rfind('\n') + 1]
        self._offset += len(complete)
        fields = complete.split()  # the last line's: monotonic_ns traced tracemalloc
        if len(fields) >= 3:
            self.latest = (int(fields[-2]), int(fields[-1]))
        return self.latest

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
Soak: a node at a high rate for a long run, its memory sampled to show whether it stays flat.

``iscm-bench --soak SECONDS`` (or ``python -m iscm_ros.tools.bench.soak --soak SECONDS``).
Three targets (``--soak-node``, ``--soak-drive-flood``; :data:`~.targets.TARGETS`):

* ``iscm_node``: its fixed loop, ``publish_rate`` ticks a second on the node clock;
* ``macpherson_node``: its shaker-rig loop, the same way;
* ``iscm_node_flood``: iscm_node with ``drive.mode:=joint_state`` on the crank joint, driven
  by a JointState flood on ``drive_joint_states`` (default 10 kHz) from an
  :mod:`iscm-replay <iscm_ros.tools.replay>` process playing one crank revolution a second
  in a loop, every sample stamped on the flood's grid (:mod:`.flood`).  The node publishes
  once per accepted sample, stamped with its stamp, so the gaps in its output stamps count
  the input samples it never published (dropped by its depth-1 subscription, or refused).

The node runs in its own process (its ``main``, unchanged) on a random localhost-only
``ROS_DOMAIN_ID``; this process subscribes to all its state topics (raw, nothing
deserialised; the topic lists are :mod:`iscm_ros.interface`'s) and, every
``sample_period`` seconds, records

* RSS of the node process (``VmRSS`` of ``/proc/<pid>/status``);
* the node's Python heap: the node process is started with ``-X tracemalloc`` and a reporter
  thread (:func:`~.heap.node_with_heap_reports`) that appends
  ``tracemalloc.get_traced_memory()`` to a file.  The heap cannot be read from outside a
  process, and the node itself stays unchanged; tracemalloc's own tables
  (``tracemalloc.get_tracemalloc_memory()``) are recorded too, as they are part of the
  traced process's RSS;
* JointState messages received and missed ticks: gaps in the JointState stamps longer
  than one period (of ``publish_rate``, or of the flood), counted in periods;
* CPU of the node process (utime + stime of ``/proc/<pid>/stat``, all its threads).

After the warm-up the slopes are Theil-Sen estimates (the median of the pairwise slopes:
one allocator step or a garbage collection does not tilt them).  With ``top_frames`` the
node takes a tracemalloc snapshot at the end of the warm-up and one at the end; the
largest growths between them, by source line, are reported.

Tracing has a price: every allocation is recorded, so the traced node takes more CPU,
misses more ticks on a busy machine, and its RSS carries tracemalloc's tables.
``trace_heap=False`` (``--rss-only``) runs the installed node as users start it,
for the RSS, CPU and missed ticks a user gets; the traced run is for the heap.

One module per job: :mod:`.targets` (what is soaked), :mod:`.heap` (the reporter inside
the traced node, its reader outside), :mod:`.flood` (the flood's recording and command),
:mod:`.run` (one run: processes, warm-up, samples), :mod:`.result` (the samples and their
Theil-Sen slopes), :mod:`.report` (the text report) and :mod:`.cli` (the options).
"""

from iscm_ros.tools.bench.soak.cli import build_parser, main
from iscm_ros.tools.bench.soak.flood import FLOOD_RATE_HZ, flood_recording
from iscm_ros.tools.bench.soak.heap import node_with_heap_reports, traced_node_command
from iscm_ros.tools.bench.soak.report import format_report
from iscm_ros.tools.bench.soak.result import SoakResult, SoakSample, theil_sen_slope
from iscm_ros.tools.bench.soak.run import run_soak
from iscm_ros.tools.bench.soak.targets import SoakTarget, TARGETS

__all__ = [
    'build_parser', 'FLOOD_RATE_HZ', 'flood_recording', 'format_report', 'main',
    'node_with_heap_reports', 'run_soak', 'SoakResult', 'SoakSample', 'SoakTarget', 'TARGETS',
    'theil_sen_slope', 'traced_node_command',
]

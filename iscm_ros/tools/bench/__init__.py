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
iscm-bench: how fast the kinematics and iscm_node are, in one table.

One run measures

1. the kinematics: :func:`~iscm_ros.kinematics.solve_state` per state (scalar),
   :func:`~iscm_ros.kinematics.solve_states` throughput over 10^6 samples, and
   the numerical :class:`~iscm_ros.kinematics.multibody.MultibodySolver` (warm) per state
   as the reference the closed form is compared with;
2. iscm_node, started in its own process exactly as users start it (the
   executable, ``--ros-args --params-file config/iscm.yaml -p
   publish_rate:=...``), once per executor and publish rate, each run on its
   own random ``ROS_DOMAIN_ID`` with localhost-only discovery;
3. the straightforward baseline node of :mod:`iscm_ros.tools.bench_baseline`,
   measured the same way, so every node figure also reads as a ratio;
4. the MacPherson corner (:mod:`.suspension`): its scalar and NumPy kinematics against
   the closed form of its ISCM, and macpherson_node (``config/macpherson.yaml``) run like
   iscm_node, on joint_states and its ten Float64 topics, next to the corner baseline
   (``bench_baseline --corner``: the same job, file and topics, done the straightforward
   way);
5. the same nodes under typed subscribers (:mod:`.typed`), the load most users put on
   them, next to the C reference publisher of :mod:`.floor` (iscm_node's seven typed
   messages through rcl, no Python: the middleware's floor), each node's CPU also as a
   ratio to that floor;
6. the drive (:mod:`.drive`): a 1 kHz JointState input on ``drive_joint_states``,
   input-stamp -> output-receipt latency and CPU of iscm_node in ``drive.mode
   joint_state`` against a straightforward subscribe-solve-publish node
   (``bench_baseline --drive``).

Sections 5 and 6 run at the first rate of ``--rates``; ``--sections`` picks a subset.

A node run: this process subscribes to all the node's state topics (its own rclpy
context, an EventsExecutor thread; raw subscriptions except in section 5: the CDR
bytes are not deserialised, the JointState stamp is read from its fixed offset), waits
for every topic to deliver, lets a warm-up pass, then records for ``--duration``
seconds:

* achieved rate: messages received per second on each topic (the table shows
  the slowest of the seven) against the nominal rate;
* period deviation: ``|stamp[i+1] - stamp[i] - 1/rate|`` over the received
  JointState stamps (p50, p99, max);
* CPU: utime + stime of the node process from ``/proc/<pid>/stat`` over the
  window, as a fraction of one core (all its threads, DDS ones included);
* latency: receipt time (``time.time_ns()`` in the subscriber callback)
  minus the JointState header stamp (p50, p99).

Targets are printed as PASS/FAIL; they never change the exit status unless
``--strict`` is given.  Exit status 1 means a measurement could not be made.

One module per concern: :mod:`.files` (what to run, which parameter file),
:mod:`.kinematics` (timing the maths), :mod:`.cpu` (/proc), :mod:`.recorder` (the DDS
subscriber), :mod:`.node_run` (one node process measured), :mod:`.suspension` (the
MacPherson section), :mod:`.typed` and :mod:`.floor` (typed subscribers, the C floor and
its build), :mod:`.drive` (the drive section and its input feed), :mod:`.sections` (each part of
the report and its rows: add a :class:`~.sections.Section` to plug in another),
:mod:`.targets` (figures, ratios, PASS/FAIL), :mod:`.table` (the text table) and
:mod:`.cli` (options, the run, the exit status).
"""

from iscm_ros.interface import STATE_TOPICS
from iscm_ros.tools.bench.cli import build_parser, main, run
from iscm_ros.tools.bench.sections import evaluate, Section, SECTIONS
from iscm_ros.tools.bench.table import format_table
from iscm_ros.tools.bench.targets import CONTEXT_FIGURES, NODE_FIGURES

__all__ = [
    'build_parser', 'CONTEXT_FIGURES', 'evaluate', 'format_table', 'main', 'NODE_FIGURES',
    'run', 'Section', 'SECTIONS', 'STATE_TOPICS',
]

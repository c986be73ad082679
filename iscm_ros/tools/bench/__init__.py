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
3. the straightforward baseline node of :mod:`.baseline`,
   measured the same way, so every node figure also reads as a ratio;
4. the MacPherson corner (:mod:`.sections.suspension`): its scalar and NumPy kinematics
   against the closed form of its ISCM, and macpherson_node (``config/macpherson.yaml``)
   run like iscm_node, on joint_states and its ten Float64 topics, next to the corner
   baseline (``baseline --corner``: the same job, file and topics, done the
   straightforward way);
5. the same nodes under typed subscribers (:mod:`.sections.typed`), the load most users
   put on them, next to the C reference publisher of :mod:`.floor` (iscm_node's seven
   typed messages through rcl, no Python: the middleware's floor), each node's CPU also
   as a ratio to that floor;
6. the drive (:mod:`.sections.drive`): a 1 kHz JointState input on ``drive_joint_states``,
   input-stamp -> output-receipt latency and CPU of iscm_node in ``drive.mode
   joint_state`` against a straightforward subscribe-solve-publish node
   (``baseline --drive``).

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

``iscm-bench --soak SECONDS`` runs the long-run memory soak instead (:mod:`.soak`).

Why here, inside the installed package, and not in a top-level ``benchmarks/`` as
python-control has: ``iscm-bench`` is an installed executable users run against their
installed nodes, and its node runs start the baselines, rclpy's floor and the soak's
traced node as ``python -m iscm_ros.tools.bench...`` in child processes, which need them
importable wherever iscm_ros is installed.  python-control's benchmarks are for its
developers, run from a checkout; these are part of what the package ships.

One module per job:

* :mod:`.cli` -- options, one run over every section, the exit status;
  :mod:`.arguments` -- the option types (shared with the soak's);
* :mod:`.section` -- the :class:`~.section.Section` type;
* :mod:`.sections` -- the sections, one module each, found by listing the folder:
  ``kinematics`` (timing the maths), ``nodes`` (iscm_node against the baseline),
  ``suspension`` (the MacPherson corner and macpherson_node), ``typed`` (typed
  subscribers and the floors), ``drive`` (the driven node and its input feed);
* what they run: :mod:`.node_run` (one node process measured, :class:`~.node_run.Runs`),
  :mod:`.files` (commands, parameter files, the child environment),
  :mod:`.baseline` (the straightforward nodes measured against), :mod:`.floor` (the C
  floor and its build), :mod:`.python_floor` (rclpy's floor);
* how they measure: :mod:`.recorder` (:class:`~.recorder.Recorder`, the one background
  DDS listener of the bench, the soak, the replay demo and the tests, and
  :class:`~.recorder.StateStream`, a node's state topics on it), :mod:`.cpu` (/proc);
* the report: :mod:`.targets` (figures, ratios, PASS/FAIL), :mod:`.table` (the text
  table);
* :mod:`.soak` -- the memory soak (its own package: targets, heap reporter, flood, run,
  result, report, options);
* :mod:`.replay_demo` -- macpherson_node following the shipped damper recording, measured
  (the figure of docs; ``python -m iscm_ros.tools.replay_demo`` forwards to it).

Adding a section (say the ride node's) is one file and nothing else: write
``bench/sections/ride.py`` with its ``measure(settings)``, ``rows(data)`` (and
``errors(data)``) and ``SECTION = Section('ride', measure, rows, errors, order=60)`` at
its end.  :data:`.sections.SECTIONS` finds it; ``--sections ride``, the table and the
JSON follow.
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

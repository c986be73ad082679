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
The node section: iscm_node per executor and rate, next to the baseline node.

Each run is :func:`~iscm_ros.tools.bench.node_run.measure_node`: the node in its own
process and domain, started as users start it (``--ros-args --params-file ... -p
publish_rate:=...``), recorded on its seven state topics.
"""

from __future__ import annotations

from typing import Any

from iscm_ros.tools.bench.node_run import measure_node, Runs
from iscm_ros.tools.bench.section import Section
from iscm_ros.tools.bench.targets import node_errors, node_rows


def measure_nodes(settings: dict[str, Any]) -> list[dict[str, Any]]:
    """Run the baseline, then iscm_node per executor, at each rate of ``settings``."""
    runs = Runs()
    for rate in settings['rates']:
        commands = [('baseline', settings['baseline_command'], None)]
        commands += [('iscm_node', settings['node_command'], executor)
                     for executor in settings['executors']]
        for name, command, executor in commands:
            runs.keep(measure_node(command, settings['params_file'], rate,
                                   settings['duration'], settings['warmup'], executor=executor,
                                   avoid_domains=runs.used), name, rate, executor)
    return runs.nodes


SECTION = Section('nodes', measure_nodes, node_rows, node_errors, order=20)

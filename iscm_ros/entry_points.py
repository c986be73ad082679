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
The installed executables (setup.py's console_scripts): each handles SIGINT and SIGTERM first.

Every entry here installs :data:`~iscm_ros.node.shutdown.STOP` before its module (rclpy,
NumPy, matplotlib: up to half a second) is imported, so no signal at any moment of a
process's life ends it with a traceback (:mod:`iscm_ros.node.shutdown`).  Executables that
run until stopped (the nodes, iscm-replay, iscm-monitor, iscm-record, iscm-skyhook) finish
what they do and exit 0; the tools that compute a result are *abortable*: a signal ends
them at once, with 128 + its number and no half-written output.
"""

from __future__ import annotations

from typing import Callable

from iscm_ros.node.shutdown import launch

#: Console script -> (module whose ``main`` it runs, abortable).
EXECUTABLES: dict[str, tuple[str, bool]] = {
    'iscm_node': ('iscm_ros.node.iscm_node', False),
    'macpherson_node': ('iscm_ros.node.macpherson_node', False),
    'iscm-replay': ('iscm_ros.tools.replay', False),
    'iscm-monitor': ('iscm_ros.tools.monitor', False),
    'iscm-record': ('iscm_ros.tools.record', False),
    'iscm-sweep': ('iscm_ros.tools.sweep', True),
    'iscm-suspension': ('iscm_ros.tools.suspension_sweep', True),
    'iscm-urdf': ('iscm_ros.tools.urdf', True),
    'macpherson-urdf': ('iscm_ros.tools.macpherson_urdf', True),
    'iscm-bench': ('iscm_ros.tools.bench', True),
    'iscm-ride': ('iscm_ros.tools.ride', True),
    'iscm-skyhook': ('iscm_ros.tools.skyhook', False),
    'iscm-ride-tradeoff': ('iscm_ros.tools.ride_tradeoff', True),
}


def _entry(executable: str) -> Callable[[], int]:
    module, abortable = EXECUTABLES[executable]

    def main() -> int:
        return launch(module, abortable)

    main.__name__ = main.__qualname__ = executable.replace('-', '_')
    main.__doc__ = f'Run ``{executable}``: ``{module}.main()`` behind the shutdown path.'
    return main


iscm_node = _entry('iscm_node')
macpherson_node = _entry('macpherson_node')
iscm_replay = _entry('iscm-replay')
iscm_monitor = _entry('iscm-monitor')
iscm_record = _entry('iscm-record')
iscm_sweep = _entry('iscm-sweep')
iscm_suspension = _entry('iscm-suspension')
iscm_urdf = _entry('iscm-urdf')
macpherson_urdf = _entry('macpherson-urdf')
iscm_bench = _entry('iscm-bench')
iscm_ride = _entry('iscm-ride')
iscm_skyhook = _entry('iscm-skyhook')
iscm_ride_tradeoff = _entry('iscm-ride-tradeoff')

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

"""What the bench runs and reads: the node, baseline and rclpy-floor commands, parameters."""

from __future__ import annotations

import os
import shutil
import sys

import iscm_ros
from iscm_ros.interface import (DEFAULT_JOINT_NAMES, FLOAT_TOPICS, JOINT_STATES_TOPIC,
                                STATE_QOS_DEPTH)
from iscm_ros.tools.ros_env import find_node_executable, isolated_environment

#: The directory that holds the iscm_ros package (the source tree, or site-packages).
SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(iscm_ros.__file__)))
BASELINE_MODULE = 'iscm_ros.tools.bench.baseline'
#: Run as ``python -m``: no module of the bench package imports it.
PYTHON_FLOOR_MODULE = 'iscm_ros.tools.bench.python_floor'


def node_command() -> list[str]:
    """Return the iscm_node command: the installed executable, else ``python -m``."""
    found = find_node_executable()
    return [found] if found else [sys.executable, '-m', 'iscm_ros.node.iscm_node']


def baseline_command() -> list[str]:
    """Return the baseline node command."""
    return [sys.executable, '-m', BASELINE_MODULE]


def macpherson_command() -> list[str]:
    """Return the macpherson_node command: the installed executable, else ``python -m``."""
    found = shutil.which('macpherson_node', path=os.path.dirname(sys.executable)) or \
        shutil.which('macpherson_node')
    return [found] if found else [sys.executable, '-m', 'iscm_ros.node.macpherson_node']


def python_floor_command(rate: float, relay: bool = False) -> list[str]:
    """Return rclpy's floor (:mod:`.python_floor`) for iscm_node's seven messages at ``rate``."""
    return ([sys.executable, '-m', PYTHON_FLOOR_MODULE] + ['--relay'] * relay
            + [repr(float(rate)), str(STATE_QOS_DEPTH), JOINT_STATES_TOPIC,
               ','.join(DEFAULT_JOINT_NAMES)] + list(FLOAT_TOPICS))


def default_params_file(name: str = 'iscm.yaml') -> str:
    """Find config/``name`` of this source tree, else of the installed package share."""
    candidates = [os.path.join(SOURCE_ROOT, 'config', name)]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(os.path.join(get_package_share_directory('iscm_ros'),
                                       'config', name))
    except Exception:  # not in an ament index: fall through to the prefix
        pass
    candidates.append(os.path.join(sys.prefix, 'share', 'iscm_ros', 'config', name))
    for candidate in candidates:
        if os.path.isfile(candidate):
            return candidate
    raise FileNotFoundError(f'config/{name} not found: pass --params-file')


def ros_environment(domain_id: int) -> dict[str, str]:
    """Return the environment of a node process on its own localhost-only domain."""
    env = isolated_environment(domain_id)
    # ``python -m iscm_ros...`` must import this very package.
    env['PYTHONPATH'] = os.pathsep.join(
        [SOURCE_ROOT] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p])
    return env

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

"""What a soak starts and listens to: the node, its topics, its drive (``--soak-node``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

from iscm_ros.interface import (DEFAULT_JOINT_NAMES, FLOAT_TOPICS, JOINT_STATES_TOPIC,
                                MACPHERSON_FLOAT_TOPICS)
from iscm_ros.tools.bench.files import macpherson_command, node_command


@dataclass(frozen=True)
class SoakTarget:
    """What a soak starts and listens to: a node, its topics, its drive."""

    name: str
    node_module: str
    float_topics: tuple[str, ...]
    installed_command: Callable[[], list[str]]
    #: ``-p name:=value`` of the node besides ``publish_rate``.
    parameters: tuple[tuple[str, str], ...] = ()
    #: The JointState name a flood on ``drive_joint_states`` drives (None: the node's clock).
    flood_joint: Optional[str] = None

    @property
    def topics(self) -> tuple[str, ...]:
        """Return the state topics of one tick, JointState first."""
        return (JOINT_STATES_TOPIC,) + self.float_topics


ISCM_TARGET = SoakTarget('iscm_node', 'iscm_ros.node.iscm_node', FLOAT_TOPICS, node_command)
TARGETS = {target.name: target for target in (
    ISCM_TARGET,
    SoakTarget('macpherson_node', 'iscm_ros.node.macpherson_node', MACPHERSON_FLOAT_TOPICS,
               macpherson_command),
    SoakTarget('iscm_node_flood', ISCM_TARGET.node_module, FLOAT_TOPICS, node_command,
               parameters=(('drive.mode', 'joint_state'), ('drive.joint', DEFAULT_JOINT_NAMES[0])),
               flood_joint=DEFAULT_JOINT_NAMES[0]),
)}
#: The targets ``--soak-node`` names (the flood is ``--soak-drive-flood``).
NODE_TARGETS = ('iscm_node', 'macpherson_node')

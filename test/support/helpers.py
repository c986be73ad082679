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

"""Pure helpers shared by the tests (no ROS import): angles, URDF poses, ROS names, domains."""

import math
import os
import random

import numpy as np

_TWO_PI = 2.0 * math.pi


def angle_difference(a, b):
    """
    Return a - b reduced to [-pi, pi] [rad], for scalars or arrays.

    The exact IEEE remainder: no rounding, no branch-cut surprise near +-pi.
    """
    difference = np.subtract(a, b, dtype=float)
    if difference.ndim == 0:
        return math.remainder(float(difference), _TWO_PI)
    return np.vectorize(math.remainder, otypes=[float])(difference, _TWO_PI)


def set_configuration(model, configuration):
    """
    Pose the yourdfpy ``model`` at ``configuration`` (joint name -> value), recomputed.

    trimesh's scene graph caches transforms under a hash of the joint transforms that a
    configuration next to the previous one (a joint within ~1e-7) can leave unchanged:
    its transforms then come back stale by ~1e-9 m (seen: a 3.8e-9 m loop gap in a node's
    JointState stream that closes to 1e-17 m).  Passing through a distant pose, read once,
    makes the next read recompute.
    """
    model.update_cfg({name: value + 1.0 for name, value in configuration.items()})
    model.get_transform(model.base_link)
    model.update_cfg(configuration)


def is_ros_module(name: str) -> bool:
    """Tell whether importing module ``name`` needs ROS 2 (rclpy, messages, launch, ament)."""
    top = name.split('.')[0]
    return top.startswith(('rcl', 'rmw', 'rosidl', 'launch')) \
        or top.endswith(('_msgs', '_srvs', '_interfaces')) \
        or top in ('builtin_interfaces', 'ament_index_python')


#: The domain ids ROS 2 allows on Linux (above 101 the ports reach the ephemeral range).
DOMAIN_IDS = range(1, 102)


def worker_domain_ids() -> list[int]:
    """
    Return the domain ids this pytest process may use: its own share of DOMAIN_IDS.

    Under pytest-xdist worker ``gwK`` of N takes the ids whose rank in DOMAIN_IDS is K
    modulo N, so two workers never share a domain and never see each other's nodes; a
    serial run (no worker) takes them all.
    """
    worker = os.environ.get('PYTEST_XDIST_WORKER', '')
    count = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))
    index = int(worker[2:]) if worker.startswith('gw') else 0
    return [domain for rank, domain in enumerate(DOMAIN_IDS) if rank % count == index]


def random_domain_id() -> int:
    """Pick a random domain id of this worker's share, a fresh one for each test."""
    return random.SystemRandom().choice(worker_domain_ids())

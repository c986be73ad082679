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
The quarter car of a parameter file: what ``iscm-ride`` and ``iscm-ride-tradeoff`` read.

The ROS 2 parameter file of ``macpherson_node`` (its corner's ``hardpoints.*`` and
``travel.*``, the ride's ``quarter_car.*``, ``spring.*``, ``damper.*``, ``tyre.*`` and
``road.*``) to a :class:`~iscm_ros.ride.QuarterCar` and its road.  ROS-free.
"""

from __future__ import annotations

from typing import Any

from iscm_ros.interface import MACPHERSON_NODE_NAME
from iscm_ros.parameters import ConfigError, load_parameter_file
from iscm_ros.parameters.corner import build_corner_config, unknown_corner_parameters
from iscm_ros.ride import build_ride_parameters, build_road, QuarterCar, unknown_ride_parameters
from iscm_ros.suspension import SuspensionError
from iscm_ros.tools.cli import UsageError


def load_quarter_car(path: str) -> tuple[QuarterCar, Any, list[str]]:
    """Read the corner and ride parameters of ``path``: the model, its road, warnings."""
    try:
        values = load_parameter_file(path, node_name=MACPHERSON_NODE_NAME)
        corner = build_corner_config(values).corner
        ride = build_ride_parameters(values)
        road = build_road(ride.road)
    except (ConfigError, SuspensionError) as error:
        raise UsageError(str(error)) from None
    warnings = unknown_corner_parameters(values) + unknown_ride_parameters(values)
    return QuarterCar(corner, ride.quarter_car), road, warnings

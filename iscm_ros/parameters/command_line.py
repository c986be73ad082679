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
What must be checked in ``--ros-args`` before rcl reads them, and only that.

The values a node starts with are validated once, by the node, on what rcl resolved
(its file-key matching and precedence).  Two things cannot wait for that:

* a parameter file rcl refuses gets rcl's "Error parsing a event near line 3", and
  some malformed files (an empty one, nested arrays) rcl accepts silently:
  :func:`~iscm_ros.parameters.ros_yaml.check_parameter_file` says what is wrong;
* rcl keeps one value per type and rclpy reads the first type set, so a ``-p`` of
  another type than an earlier value (``-p ground_length:=abc`` over a file's 0.03)
  is dropped without a word: each ``-p`` of a known name is type-checked here.

ROS-free.
"""

from __future__ import annotations

from typing import Mapping

from iscm_ros.parameters.ros_yaml import check_parameter_file, parse_yaml, value_error
from iscm_ros.parameters.spec import ConfigError, index, ParameterSpec, RCLPY_PARAMETERS, refusal
import yaml

_RCLPY_SPECS = index(RCLPY_PARAMETERS)


def ros_arguments(args: list[str]) -> list[tuple[str, str]]:
    """Return the (flag, value) pairs of the ``--ros-args`` sections of ``args``."""
    pairs = []
    in_ros_args = False
    for position, token in enumerate(args):
        if token == '--ros-args':
            in_ros_args = True
        elif token == '--':
            in_ros_args = False
        elif in_ros_args and token.startswith('-') and position + 1 < len(args):
            pairs.append((token, args[position + 1]))
    return pairs


def check_ros_arguments(args: list[str], specs: Mapping[str, ParameterSpec]) -> None:
    """Raise :class:`ConfigError` for a parameter file or a ``-p`` rcl would mishandle."""
    for flag, argument in ros_arguments(args):
        if flag == '--params-file':
            check_parameter_file(argument)
        elif flag in ('-p', '--param') and ':=' in argument:
            name, text = argument.split(':=', 1)
            try:
                value = parse_yaml(text)
            except (yaml.YAMLError, ValueError, RecursionError):
                raise ConfigError(f'-p {argument}: the value is not valid YAML') from None
            reason = value_error(value)
            if reason is not None:
                raise refusal(name, value, reason)
            spec = specs.get(name) or _RCLPY_SPECS.get(name)
            if spec is not None:  # 'node:name' (one node's) is rcl's to match
                spec.check_type(value)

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

"""Parameter rules, pure and ROS-free: the spec machinery, iscm_node's table, ROS-YAML files."""

from iscm_ros.parameters.command_line import check_ros_arguments, ros_arguments
from iscm_ros.parameters.iscm_node import (build_config, check_value, GEOMETRY_PARAMETERS,
                                           MAX_CRANK_ACCELERATION, MAX_CRANK_VELOCITY,
                                           NodeConfig, PARAMETERS, ROS_PARAMETERS, SPECS,
                                           unknown_parameter_warnings)
from iscm_ros.parameters.ros_yaml import (check_parameter_file, load_parameter_file, parse_yaml,
                                          RosYamlLoader)
from iscm_ros.parameters.spec import (check_values, ConfigError, ParameterSpec,
                                      RCLPY_PARAMETERS, refusal)

__all__ = [
    'build_config', 'check_parameter_file', 'check_ros_arguments', 'check_value',
    'check_values', 'ConfigError', 'GEOMETRY_PARAMETERS', 'load_parameter_file',
    'MAX_CRANK_ACCELERATION', 'MAX_CRANK_VELOCITY', 'NodeConfig', 'PARAMETERS', 'ParameterSpec',
    'parse_yaml', 'RCLPY_PARAMETERS', 'refusal', 'ROS_PARAMETERS', 'ros_arguments',
    'RosYamlLoader', 'SPECS', 'unknown_parameter_warnings',
]

"""The parameter rules of iscm_node, pure and ROS-free: the table, validation, ROS-YAML files."""

from iscm_ros.parameters.iscm_parameters import (build_config, check_value, ConfigError,
                                                 GEOMETRY_PARAMETERS, load_parameter_file,
                                                 MAX_CRANK_ACCELERATION, MAX_CRANK_VELOCITY,
                                                 NodeConfig, PARAMETERS, ParameterSpec, parse_yaml,
                                                 ROS_PARAMETERS, RosYamlLoader, SPECS,
                                                 unknown_parameter_warnings)

__all__ = [
    'build_config', 'check_value', 'ConfigError', 'GEOMETRY_PARAMETERS', 'load_parameter_file',
    'MAX_CRANK_ACCELERATION', 'MAX_CRANK_VELOCITY', 'NodeConfig', 'PARAMETERS', 'ParameterSpec',
    'parse_yaml', 'ROS_PARAMETERS', 'RosYamlLoader', 'SPECS', 'unknown_parameter_warnings',
]

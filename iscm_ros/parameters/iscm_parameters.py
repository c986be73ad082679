"""
The parameters of iscm_node: names, defaults, limits, validation, YAML.

One table (:data:`PARAMETERS`) serves the node (its ParameterDescriptors),
the sweep tool and the docs, so they can never disagree.  Validation is pure
and raises :class:`ConfigError` naming the parameter, the value given and
the rule it breaks.  ROS-free.

Typing rule (as ROS 2 itself applies it): a double parameter takes a YAML
float only; ``publish_rate: 50`` must be written ``50.0``.
"""

from __future__ import annotations

from dataclasses import dataclass
import difflib
import fnmatch
import math
import re
from typing import Any, Mapping, Optional, Union

from iscm_ros.interface import DEFAULT_JOINT_NAMES, EXECUTORS, MAX_PUBLISH_RATE, NODE_NAME
from iscm_ros.kinematics.geometry import ASSEMBLY_BRANCHES, check_length, Geometry, GeometryError
import yaml

MAX_CRANK_VELOCITY = 10000.0
MAX_CRANK_ACCELERATION = 1.0e6

Value = Union[float, int, str, list]


class RosYamlLoader(yaml.SafeLoader):
    """
    PyYAML's safe loader with the scalar rules of ROS 2 parameter files.

    PyYAML follows YAML 1.1, where ``1e3`` is a string, ``1_000`` an integer and
    ``2024-01-01`` a date; rcl (libyaml plus strtol/strtod) reads a double, a string and
    a string.  Integers and floats here are the YAML 1.2 core ones; no timestamps.
    """


RosYamlLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers
            if tag not in ('tag:yaml.org,2002:int', 'tag:yaml.org,2002:float',
                           'tag:yaml.org,2002:timestamp')]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
RosYamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:int', re.compile(r'^[-+]?[0-9]+$'), list('-+0123456789'))
RosYamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?'
               r'|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$'),
    list('-+.0123456789'))


def parse_yaml(text: Any) -> Any:
    """Parse YAML text or a stream with :class:`RosYamlLoader`."""
    return yaml.load(text, Loader=RosYamlLoader)  # noqa: S506 - a SafeLoader subclass


class ConfigError(ValueError):
    """A parameter value that the node refuses, with the reason."""


@dataclass(frozen=True)
class ParameterSpec:
    """One ROS parameter of iscm_node."""

    name: str
    default: Value
    description: str
    read_only: bool = False
    minimum: Optional[float] = None
    maximum: Optional[float] = None


PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('ground_length', 0.030,
                  'L1: distance O->C between crank pivot and slider pivot [m], '
                  'within [1e-9, 1e6]; slider_offset < |ground_length - crank_length|'),
    ParameterSpec('crank_length', 0.010, 'L2: crank O->A [m], within [1e-9, 1e6]'),
    ParameterSpec('slider_offset', 0.005,
                  'L4: slider arm C->B, offset of the coupler line from C [m], '
                  'within [1e-9, 1e6]'),
    ParameterSpec('assembly_branch', 'positive',
                  "assembly, the +/- root of paper Eq. 12: 'positive' (paper's, "
                  "theta3 = theta4 + 90 deg) or 'negative' (mirrored)", read_only=True),
    ParameterSpec('initial_crank_angle', 0.0, 'theta2(t0): crank angle at start [rad]',
                  read_only=True),
    ParameterSpec('crank_velocity', 15.0, 'omega2: crank angular velocity at t0 [rad/s]',
                  minimum=-MAX_CRANK_VELOCITY, maximum=MAX_CRANK_VELOCITY),
    ParameterSpec('crank_acceleration', 0.0,
                  'alpha2: constant crank angular acceleration [rad/s^2]',
                  minimum=-MAX_CRANK_ACCELERATION, maximum=MAX_CRANK_ACCELERATION),
    ParameterSpec('publish_rate', 100.0,
                  'rate of state computation and publication [Hz]',
                  minimum=0.0, maximum=MAX_PUBLISH_RATE),
    ParameterSpec('joint_names', list(DEFAULT_JOINT_NAMES),
                  'JointState names of the crank (theta2), slider (theta4) and '
                  'coupler (L3) joints', read_only=True),
    ParameterSpec('frame_id', 'base_link', 'frame of the markers (ground O at its origin)',
                  read_only=True),
    ParameterSpec('marker_rate', 10.0,
                  'rate of mechanism_markers [Hz]: every N-th tick, '
                  'N = max(1, round(publish_rate / marker_rate)); 0 disables them',
                  minimum=0.0, maximum=MAX_PUBLISH_RATE),
    ParameterSpec('executor', 'events',
                  "rclpy executor: 'events' (EventsExecutor) or 'single_threaded'",
                  read_only=True),
)

SPECS: dict[str, ParameterSpec] = {spec.name: spec for spec in PARAMETERS}
GEOMETRY_PARAMETERS = ('ground_length', 'crank_length', 'slider_offset', 'assembly_branch')
#: Parameters the ROS client library owns; accepted in files, not ours to check.
ROS_PARAMETERS = ('use_sim_time', 'start_type_description_service')


@dataclass(frozen=True)
class NodeConfig:
    """A complete, validated parameter set of iscm_node."""

    geometry: Geometry
    initial_crank_angle: float
    crank_velocity: float
    crank_acceleration: float
    publish_rate: float
    joint_names: tuple[str, str, str]
    frame_id: str
    marker_rate: float
    executor: str

    @property
    def marker_divider(self) -> int:
        """Publish markers every this many ticks; 0 when they are disabled."""
        if self.marker_rate == 0.0:
            return 0
        return max(1, round(self.publish_rate / self.marker_rate))


def _type_name(value: Any) -> str:
    return {bool: 'bool', int: 'integer', float: 'double', str: 'string',
            list: 'array'}.get(type(value), type(value).__name__)


def _check_type(name: str, value: Any) -> None:
    default = SPECS[name].default
    expected = type(default)
    if expected is list:
        ok = isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value)
        wanted = 'a list of strings'
    else:
        ok = type(value) is expected
        article = 'an' if _type_name(default)[0] in 'aeiou' else 'a'
        wanted = f'{article} {_type_name(default)}'
        if expected is float and type(value) is int:
            # Not float(value): it overflows for huge ints, and its '1e+17'
            # would be a string, not a float, in a YAML file.
            raise ConfigError(f'{name} = {value!r} (integer): must be a double, '
                              f'write {value}.0')
    if value is None:
        # rclpy's value for an empty array '[]', which has no element type in ROS 2.
        raise ConfigError(f'{name} = None (no value, as for an empty array []): '
                          f'must be {wanted}')
    if not ok:
        raise ConfigError(f'{name} = {value!r} ({_type_name(value)}): must be {wanted}')


def _check_number(name: str, value: float) -> None:
    spec = SPECS[name]
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f'{name} = {value!r}: must be finite')
    if name in ('ground_length', 'crank_length', 'slider_offset'):
        try:
            check_length(name, value)
        except GeometryError as error:
            raise ConfigError(str(error)) from None
    if name == 'publish_rate' and not 0.0 < value <= MAX_PUBLISH_RATE:
        raise ConfigError(f'{name} = {value!r} Hz: must be > 0 and <= {MAX_PUBLISH_RATE} Hz')
    if spec.maximum is not None and not spec.minimum <= value <= spec.maximum:
        raise ConfigError(f'{name} = {value!r}: must be within '
                          f'[{spec.minimum!r}, {spec.maximum!r}]')


def _check_strings(name: str, value: Any) -> None:
    if name == 'assembly_branch' and value not in ASSEMBLY_BRANCHES:
        raise ConfigError(f'{name} = {value!r}: must be one of '
                          + ', '.join(repr(b) for b in ASSEMBLY_BRANCHES))
    if name == 'executor' and value not in EXECUTORS:
        raise ConfigError(f'{name} = {value!r}: must be one of '
                          + ', '.join(repr(e) for e in EXECUTORS))
    if name == 'frame_id' and not value.strip():
        raise ConfigError(f'{name} = {value!r}: must not be empty')
    if name == 'joint_names':
        names = list(value)
        if len(names) != 3:
            raise ConfigError(f'{name} = {names!r}: must name exactly 3 joints '
                              f'(crank, slider, coupler), got {len(names)}')
        if any(not joint.strip() for joint in names):
            raise ConfigError(f'{name} = {names!r}: joint names must not be empty')
        if any('\0' in joint for joint in names):
            raise ConfigError(f'{name} = {names!r}: a ROS string cannot hold a NUL character')
        try:
            for joint in names:
                joint.encode('utf-8')
        except UnicodeEncodeError:
            raise ConfigError(f'{name} = {names!r}: joint names must be valid UTF-8 text '
                              '(no lone surrogates)') from None
        if len(set(names)) != 3:
            raise ConfigError(f'{name} = {names!r}: joint names must be distinct')


def check_value(name: str, value: Any) -> None:
    """Raise :class:`ConfigError` unless ``value`` is valid for ``name`` on its own."""
    _check_type(name, value)
    if isinstance(value, (int, float)):
        _check_number(name, value)
    else:
        _check_strings(name, value)


def build_config(values: Mapping[str, Any]) -> NodeConfig:
    """
    Validate a full parameter set (missing names take their defaults).

    Raises :class:`ConfigError` for the first invalid value, then for a
    geometry that cannot turn the crank fully (see
    :func:`iscm_ros.kinematics.geometry.validate_geometry`).
    """
    merged = {spec.name: spec.default for spec in PARAMETERS}
    for name, value in values.items():
        if name in SPECS:
            merged[name] = value
    for name, value in merged.items():
        check_value(name, value)
    try:
        geometry = Geometry(*(merged[name] for name in GEOMETRY_PARAMETERS))
    except GeometryError as error:
        raise ConfigError(str(error)) from None
    return NodeConfig(
        geometry=geometry,
        initial_crank_angle=merged['initial_crank_angle'],
        crank_velocity=merged['crank_velocity'],
        crank_acceleration=merged['crank_acceleration'],
        publish_rate=merged['publish_rate'],
        joint_names=tuple(merged['joint_names']),
        frame_id=merged['frame_id'],
        marker_rate=merged['marker_rate'],
        executor=merged['executor'],
    )


def unknown_parameter_warnings(names: Any) -> list[str]:
    """One warning per name that is not a parameter of iscm_node."""
    known = list(SPECS) + list(ROS_PARAMETERS)
    warnings = []
    for name in map(str, names):  # YAML keys need not be strings
        if name in known or name.startswith('qos_overrides.'):
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        hint = f"; did you mean '{close[0]}'?" if close else ''
        warnings.append(f"unknown parameter '{name}' ignored{hint}")
    return warnings


def _node_key_matches(key: str, fully_qualified_name: str) -> bool:
    """ROS 2 parameter-file key matching ('/**' any segments, '*' one)."""
    if not key.startswith('/'):
        key = '/' + key
    if key == '/**':
        return True
    pattern_parts = key.strip('/').split('/')
    name_parts = fully_qualified_name.strip('/').split('/')

    def match(pattern: list[str], name: list[str]) -> bool:
        if not pattern:
            return not name
        if pattern[0] == '**':
            return any(match(pattern[1:], name[i:]) for i in range(len(name) + 1))
        return bool(name) and fnmatch.fnmatchcase(name[0], pattern[0]) and \
            match(pattern[1:], name[1:])

    return match(pattern_parts, name_parts)


def load_parameter_file(path: str, node_name: str = NODE_NAME,
                        namespace: str = '/') -> dict[str, Any]:
    """
    Read the parameters a ROS 2 parameter file gives to one node.

    Keys are matched like ``--params-file`` does: ``iscm_node`` (root
    namespace only), ``/ns/iscm_node``, ``/**/iscm_node``, ``/**``; later
    sections override earlier ones.  Raises :class:`ConfigError` for a
    missing or malformed file.
    """
    try:
        with open(path, encoding='utf-8') as stream:
            document = parse_yaml(stream)
    except OSError as error:
        raise ConfigError(f'parameter file {path!r}: {error.strerror}') from None
    except UnicodeDecodeError as error:
        raise ConfigError(f'parameter file {path!r} is not UTF-8 text: {error.reason}') from None
    except (yaml.YAMLError, ValueError) as error:  # ValueError: ints > 4300 digits
        reason = ' '.join(str(error).split())
        raise ConfigError(f'parameter file {path!r} is not valid YAML: {reason}') from None
    except RecursionError:  # PyYAML composes nested collections recursively
        raise ConfigError(f'parameter file {path!r} is not valid YAML: '
                          'collections nested too deeply') from None
    if not isinstance(document, dict):
        raise ConfigError(f'parameter file {path!r}: expected a mapping of node names '
                          "to 'ros__parameters'")
    fully_qualified = namespace.rstrip('/') + '/' + node_name
    values: dict[str, Any] = {}
    for key, section in document.items():
        if not _node_key_matches(str(key), fully_qualified):
            continue
        if not isinstance(section, dict) or not isinstance(
                section.get('ros__parameters'), dict):
            raise ConfigError(f"parameter file {path!r}: section '{key}' has no "
                              "'ros__parameters' mapping")
        values.update(section['ros__parameters'])
    return values

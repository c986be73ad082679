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
ROS 2 parameter files read the way rcl reads them: scalars, sections, nested names.

:func:`check_parameter_file` checks a whole file's form, as rcl does before any node
sees it; :func:`load_parameter_file` gives the values one node takes from a file
(for the tools, which run without rcl).  Nested mappings under ``ros__parameters``
become dotted names (``hardpoints: {lower_arm_inboard: ...}`` is
``hardpoints.lower_arm_inboard``).  ROS-free.
"""

from __future__ import annotations

import fnmatch
import re
from typing import Any, Optional

from iscm_ros.interface import NODE_NAME
from iscm_ros.parameters.spec import ConfigError, refusal
import yaml

ROS_PARAMETERS_KEY = 'ros__parameters'
#: The scalar types of a ROS 2 parameter (an array holds one of them).
SCALAR_TYPES = (bool, int, float, str)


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


def value_error(value: Any) -> Optional[str]:
    """
    Return why ``value`` is no ROS 2 parameter value, or None when it is one.

    rcl refuses an array of mixed types with a message that names no parameter, and
    reads a nested array as something else; None (``~``) it reads as a string.
    """
    if value is None or type(value) in SCALAR_TYPES:
        return None
    if not isinstance(value, list):
        return 'must be a boolean, an integer, a double, a string or an array of one of them'
    if any(isinstance(element, (list, dict)) for element in value):
        return 'an array cannot hold arrays or mappings'
    if len({type(element) for element in value}) > 1:
        return 'an array must hold elements of one type (no mixed integers and doubles)'
    if value and type(value[0]) not in SCALAR_TYPES:
        return 'an array must hold booleans, integers, doubles or strings'
    return None


def flatten(parameters: dict) -> dict[str, Any]:
    """Return nested mappings as dotted names, as rcl does: {'a': {'b': 1}} -> {'a.b': 1}."""
    flat: dict[str, Any] = {}
    pending = [('', parameters)]
    while pending:
        prefix, mapping = pending.pop()
        for key, value in mapping.items():
            name = f'{prefix}{key}'
            if isinstance(value, dict):
                pending.append((name + '.', value))
            else:
                flat[name] = value
    return flat


def read_document(path: str) -> dict:
    """Return the mapping a parameter file holds; :class:`ConfigError` if it holds none."""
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
                          f"to '{ROS_PARAMETERS_KEY}'")
    return document


def _no_section(path: str, key: Any) -> ConfigError:
    return ConfigError(f"parameter file {path!r}: section '{key}' has no "
                       f"'{ROS_PARAMETERS_KEY}' mapping")


def check_parameter_file(path: str) -> None:
    """
    Raise :class:`ConfigError` unless the file has the form rcl reads.

    Every section, for any node, is checked (rcl refuses the whole file otherwise):
    a node key maps to ``ros__parameters`` (or to nested namespace keys), and every
    value is a ROS parameter value (:func:`value_error`).  The values' rules are the
    node's business, once rcl has given it the values that apply to it.
    """
    pending = [(str(key), section) for key, section in read_document(path).items()]
    while pending:
        key, section = pending.pop()
        if not isinstance(section, dict) or not section:
            raise _no_section(path, key)
        for child, value in section.items():
            if not isinstance(value, dict):
                raise _no_section(path, key)
            if child != ROS_PARAMETERS_KEY:  # a namespace: 'ns: {iscm_node: ...}'
                pending.append((f'{key}/{child}', value))
                continue
            for name, leaf in flatten(value).items():
                reason = value_error(leaf)
                if reason is not None:
                    raise ConfigError(f'parameter file {path!r}: {refusal(name, leaf, reason)}')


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
    Read the parameters a ROS 2 parameter file gives to one node, for tools without rcl.

    Keys are matched like ``--params-file`` does: ``iscm_node`` (root
    namespace only), ``/ns/iscm_node``, ``/**/iscm_node``, ``/**``; later
    sections override earlier ones; sections for other nodes are not read.
    Raises :class:`ConfigError` for a missing or malformed file.
    """
    fully_qualified = namespace.rstrip('/') + '/' + node_name
    values: dict[str, Any] = {}
    for key, section in read_document(path).items():
        if not _node_key_matches(str(key), fully_qualified):
            continue
        if not isinstance(section, dict) or not isinstance(
                section.get(ROS_PARAMETERS_KEY), dict):
            raise _no_section(path, key)
        values.update(flatten(section[ROS_PARAMETERS_KEY]))
    return values

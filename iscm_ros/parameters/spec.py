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
The parameter machinery any node of the package uses: one spec per parameter.

A node's parameters are a table of :class:`ParameterSpec`.  Every rule of a
parameter lives in its spec (type, range, ``choices``, a ``validator``), and the
description a user reads is generated from the same numbers.  Every refusal is
one line, ``<name> = <value>: <reason>``, written by :func:`refusal`.  Names may
be nested (``hardpoints.lower_arm_inboard``), as ROS 2 flattens YAML mappings.
ROS-free.
"""

from __future__ import annotations

import array
from dataclasses import dataclass, field
import difflib
import math
from typing import Any, Callable, Iterable, Mapping, Optional, Union

Value = Union[bool, int, float, str, list]
#: A rule beyond type, range and choices: raises ValueError with a one-line message.
Validator = Callable[[str, Any], None]

_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string', list: 'array'}


class ConfigError(ValueError):
    """A parameter value that the node refuses, with the reason."""


def refusal(name: str, value: Any, reason: str, detail: str = '') -> ConfigError:
    """Return the one-line error ``name = value [detail]: reason``."""
    shown = f'{value!r} {detail}' if detail else repr(value)
    return ConfigError(f'{name} = {shown}: {reason}')


def type_name(value: Any) -> str:
    """Return the ROS name of the type of ``value`` ('double', 'integer', ...)."""
    return _TYPE_NAMES.get(type(value), type(value).__name__)


def not_blank(name: str, value: str) -> None:
    """Refuse an empty or all-blank string (a validator)."""
    if not value.strip():
        raise refusal(name, value, 'must not be empty')


@dataclass(frozen=True)
class ParameterSpec:
    """
    One ROS parameter: default (its type is the parameter's), limits, rules, summary.

    ``minimum``/``maximum`` bound a number (``minimum`` excluded when
    ``exclusive_minimum``), ``choices`` list the values a string may take,
    ``validator`` checks anything else and ``rule`` says in words what it checks.
    An array's element type is the type of the default's elements.
    """

    name: str
    default: Value
    summary: str
    unit: str = ''
    read_only: bool = False
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    exclusive_minimum: bool = False
    choices: tuple = ()
    validator: Optional[Validator] = None
    rule: str = ''

    @property
    def element_type(self) -> Optional[type]:
        """Element type of an array parameter, None for a scalar."""
        if not isinstance(self.default, (list, tuple)):
            return None
        return type(self.default[0]) if self.default else str

    def expected(self) -> str:
        """Return the type the parameter takes, in words ('a double', 'a list of strings')."""
        element = self.element_type
        if element is not None:
            return f'a list of {_TYPE_NAMES[element]}s'
        name = type_name(self.default)
        return f"{'an' if name[0] in 'aeiou' else 'a'} {name}"

    def limits(self) -> str:
        """Return the range in words, as both the refusal and the description say it."""
        unit = f' {self.unit}' if self.unit else ''
        if self.exclusive_minimum:
            return f'> {self.minimum!r} and <= {self.maximum!r}{unit}'
        return f'within [{self.minimum!r}, {self.maximum!r}]{unit}'

    @property
    def description(self) -> str:
        """Return the ParameterDescriptor text: summary, unit, rules from their numbers."""
        parts = [f'{self.summary} [{self.unit}]' if self.unit else self.summary]
        if self.rule:
            parts.append(self.rule)
        if self.maximum is not None:
            parts.append(self.limits())
        if self.choices:
            parts.append('one of ' + ', '.join(repr(choice) for choice in self.choices))
        return '; '.join(parts)

    def check_type(self, value: Any) -> None:
        """Raise :class:`ConfigError` unless ``value`` has the parameter's ROS type."""
        expected = type(self.default)
        element = self.element_type
        if value is None:
            # rclpy's value for an empty array '[]', which has no element type in ROS 2.
            raise refusal(self.name, value, f'must be {self.expected()}',
                          '(no value, as for an empty array [])')
        if element is not None:
            ok = isinstance(value, (list, tuple)) and all(type(v) is element for v in value)
            if not ok and element is float and isinstance(value, (list, tuple)) and all(
                    type(v) in (int, float) for v in value):
                # As for a scalar: name the fix ([0, 0.2] -> [0.0, 0.2]).
                fixed = '[' + ', '.join(f'{v}.0' if type(v) is int else repr(v)
                                        for v in value) + ']'
                raise refusal(self.name, list(value),
                              f'must be {self.expected()}, write {fixed}', '(integers)')
        else:
            ok = type(value) is expected
            if expected is float and type(value) is int:
                # Not float(value): it overflows for huge ints, and its '1e+17'
                # would be a string, not a float, in a YAML file.
                raise refusal(self.name, value, f'must be a double, write {value}.0',
                              '(integer)')
        if not ok:
            raise refusal(self.name, value, f'must be {self.expected()}',
                          f'({type_name(value)})')

    def check(self, value: Any) -> None:
        """Raise :class:`ConfigError` unless ``value`` is valid for this parameter alone."""
        self.check_type(value)
        if isinstance(value, float) and not math.isfinite(value):
            raise refusal(self.name, value, 'must be finite')
        if self.validator is not None:
            try:
                self.validator(self.name, value)
            except ConfigError:
                raise
            except ValueError as error:  # e.g. a GeometryError, already one line
                raise ConfigError(str(error)) from None
        if self.maximum is not None:
            above = value > self.minimum if self.exclusive_minimum else value >= self.minimum
            if not (above and value <= self.maximum):
                raise refusal(self.name, value, f'must be {self.limits()}', self.unit)
        if self.choices and value not in self.choices:
            raise refusal(self.name, value, 'must be one of '
                          + ', '.join(repr(choice) for choice in self.choices))


#: Parameters rclpy declares on every node itself; ours to type-check, not to declare.
RCLPY_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('use_sim_time', False, 'take the time from /clock'),
    ParameterSpec('start_type_description_service', True,
                  'offer the type description service'),
)


def index(specs: Iterable[ParameterSpec]) -> dict[str, ParameterSpec]:
    """Return the specs by name."""
    return {spec.name: spec for spec in specs}


def plain(value: Any) -> Any:
    """Return a parameter value as :meth:`ParameterSpec.check` takes it (an array as a list)."""
    # rclpy gives integer and double arrays as array.array.
    return list(value) if isinstance(value, (array.array, tuple)) else value


def check_values(specs: Mapping[str, ParameterSpec], values: Mapping[str, Any]
                 ) -> dict[str, Any]:
    """
    Return the full parameter set: ``values`` of known names over the defaults, each checked.

    Names not in ``specs`` are ignored (see :func:`unknown_parameter_warnings`).
    Raises :class:`ConfigError` for the first invalid value, in table order.
    """
    merged = {name: spec.default for name, spec in specs.items()}
    merged.update({name: value for name, value in values.items() if name in specs})
    for name, value in merged.items():
        specs[name].check(value)
    return merged


def unknown_parameter_warnings(names: Iterable[Any], known: Iterable[str]) -> list[str]:
    """One warning per name of ``names`` not in ``known`` (nor a ``qos_overrides.`` name)."""
    known = list(known) + [spec.name for spec in RCLPY_PARAMETERS]
    warnings = []
    for name in map(str, names):  # YAML keys need not be strings
        if name in known or name.startswith('qos_overrides.'):
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        hint = f"; did you mean '{close[0]}'?" if close else ''
        warnings.append(f"unknown parameter '{name}' ignored{hint}")
    return warnings


@dataclass(frozen=True)
class NodeTable:
    """
    One node's parameters: its name, its table and the builder of its validated config.

    ``build_config`` takes a full or partial parameter set (missing names take their
    defaults) and returns the node's config or raises :class:`ConfigError` (one line).
    """

    node_name: str
    parameters: tuple[ParameterSpec, ...]
    build_config: Callable[[Mapping[str, Any]], Any]
    specs: dict[str, ParameterSpec] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'specs', index(self.parameters))

    def unknown_parameter_warnings(self, names: Iterable[Any]) -> list[str]:
        """One warning per name of ``names`` that is not a parameter of the node."""
        return unknown_parameter_warnings(names, self.specs)

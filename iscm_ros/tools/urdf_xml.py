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

"""What the URDF writers ``iscm-urdf`` and ``macpherson-urdf`` share: exact numbers, the text."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree


def xml_number(value: float) -> str:
    """Format a float exactly (shortest repr that round-trips)."""
    return repr(float(value))


def xml_vector(*values: float) -> str:
    """Format floats as a URDF vector attribute: exact, space-separated."""
    return ' '.join(xml_number(value) for value in values)


def urdf_document(robot: ElementTree.Element) -> str:
    """Return ``robot`` as the URDF file's text: XML declaration, two-space indents."""
    ElementTree.indent(robot, space='  ')
    return ('<?xml version="1.0" encoding="utf-8"?>\n'
            + ElementTree.tostring(robot, encoding='unicode') + '\n')

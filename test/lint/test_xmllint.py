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

"""package.xml is a valid package format 3 manifest (the schema of REP 149, and catkin_pkg)."""

from pathlib import Path

from catkin_pkg.package import parse_package
from lxml import etree
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
MANIFEST = REPO_ROOT / 'package.xml'
# REP 149's schema (public domain), from ros-infrastructure/rep xsd/ at commit 11ca24a:
# the <?xml-model?> address in package.xml, kept here because tests run offline.
SCHEMA = Path(__file__).resolve().parent / 'package_format3' / 'package_format3.xsd'


@pytest.mark.linter
@pytest.mark.xmllint
def test_package_xml_matches_the_format_3_schema():
    schema = etree.XMLSchema(etree.parse(str(SCHEMA)))
    document = etree.parse(str(MANIFEST))
    assert document.getroot().get('format') == '3'
    assert schema.validate(document), '\n'.join(str(error) for error in schema.error_log)


@pytest.mark.linter
@pytest.mark.xmllint
def test_package_xml_passes_catkin_pkg_validation():
    # parse_package validates what a schema cannot: name rules, version, maintainers.
    package = parse_package(str(MANIFEST))
    assert (package.name, package.package_format) == ('iscm_ros', 3)
    assert package.get_build_type() == 'ament_python'

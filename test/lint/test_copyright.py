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
Every Python source file opens with the Apache-2.0 header, as ament_copyright requires.

The header is ament_copyright's apache2 template word for word, so the files also pass
``ament_copyright`` on a ROS machine; the LICENSE file and the licence fields of
package.xml and setup.py name the same licence.
"""

import os
from pathlib import Path
import re

from catkin_pkg.package import parse_package
import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
LICENSE = 'Apache-2.0'
COPYRIGHT = re.compile(r'# Copyright \d{4}(-\d{4})? iscm_ros developers\n')
HEADER = """#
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


def _python_files() -> list[Path]:
    """Return the .py files of the repository, skipping what ament skips (., _, AMENT_IGNORE)."""
    found = []
    for folder, folders, files in os.walk(REPO_ROOT):
        folders[:] = sorted(name for name in folders if name[0] not in '._'
                            and not (Path(folder, name) / 'AMENT_IGNORE').exists())
        found += [Path(folder, name) for name in sorted(files) if name.endswith('.py')]
    return found


def _header_error(text: str) -> str:
    """Return why ``text`` does not open with the licence header ('' when it does)."""
    if text.startswith('#!'):
        text = text.partition('\n')[2]
    match = COPYRIGHT.match(text)
    if match is None:
        return 'the first line is not "# Copyright <year> iscm_ros developers"'
    if not text[match.end():].startswith(HEADER):
        return 'the Apache-2.0 header does not follow the copyright line'
    return ''


@pytest.mark.copyright
@pytest.mark.linter
def test_every_python_file_has_the_licence_header():
    errors = [f'{path.relative_to(REPO_ROOT)}: {error}' for path in _python_files()
              if (error := _header_error(path.read_text(encoding='utf-8')))]
    assert not errors, '\n'.join(errors) + (
        '\nStart each file with:\n# Copyright 2026 iscm_ros developers\n' + HEADER)


def test_the_check_refuses_a_wrong_header():
    good = '# Copyright 2026 iscm_ros developers\n' + HEADER + '\n"""Doc."""\n'
    assert _header_error(good) == ''
    assert _header_error('#!/usr/bin/env python3\n' + good) == ''
    assert _header_error('"""Doc."""\n') != ''
    assert _header_error(good.replace('2.0', '3.0')) != ''


def test_the_licence_is_named_alike_everywhere():
    text = (REPO_ROOT / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert 'END OF TERMS AND CONDITIONS' in text
    assert parse_package(str(REPO_ROOT / 'package.xml')).licenses == [LICENSE]
    assert f"license='{LICENSE}'" in (REPO_ROOT / 'setup.py').read_text(encoding='utf-8')

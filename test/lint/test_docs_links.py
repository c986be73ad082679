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

"""Every relative link of README.md and docs/*.md names a file that exists and a heading in it."""

from pathlib import Path
import re

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / 'README.md'] + sorted((ROOT / 'docs').glob('*.md'))
LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)\)')
FENCE = re.compile(r'^(```|~~~).*?^\1', re.MULTILINE | re.DOTALL)
HEADING = re.compile(r'^#{1,6} +(.+?) *$', re.MULTILINE)


def prose(text):
    """Return the page without its fenced code blocks and inline code spans."""
    return re.sub(r'`[^`\n]*`', '', FENCE.sub('', text))


def anchors(path):
    """Return the heading anchors of a page as GitHub makes them (duplicates get -1, -2...)."""
    seen = {}
    result = set()
    for title in HEADING.findall(FENCE.sub('', path.read_text(encoding='utf-8'))):
        slug = re.sub(r'[^\w\- ]', '', title.replace('`', '').strip().lower()).replace(' ', '-')
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        result.add(slug if count == 0 else f'{slug}-{count}')
    return result


def relative_links(page):
    """Yield (target path, anchor or None) of each relative link of a page."""
    for target in LINK.findall(prose(page.read_text(encoding='utf-8'))):
        if re.match(r'^[a-z][a-z0-9+.-]*:', target):
            continue
        name, _, anchor = target.partition('#')
        yield (page.parent / name).resolve() if name else page, anchor or None


@pytest.mark.parametrize('page', PAGES, ids=lambda page: page.relative_to(ROOT).as_posix())
def test_relative_links_resolve(page):
    broken = []
    for path, anchor in relative_links(page):
        if not path.exists():
            broken.append(f'{path.relative_to(ROOT)}: no such file')
        elif anchor is not None and path.suffix == '.md' and anchor not in anchors(path):
            broken.append(f'{path.relative_to(ROOT)}#{anchor}: no such heading')
    assert broken == []


def test_the_slug_is_githubs():
    page = ROOT / 'docs' / 'kinematics.md'
    assert 'position-replaces-eq-612' in anchors(page)
    assert 'errata-of-the-source-paper' in anchors(page)

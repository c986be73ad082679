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

"""Option types of ``iscm-bench`` and its soak: each value checked, with a one-line reason."""

from __future__ import annotations

import argparse

from iscm_ros.interface import MAX_PUBLISH_RATE


def positive(text: str) -> float:
    """Return ``text`` as a number > 0, else raise the option's error."""
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f'{text!r}: must be > 0')
    return value


def publish_rate(text: str) -> float:
    """Return ``text`` as a rate in (0, MAX_PUBLISH_RATE] Hz, else raise the option's error."""
    value = positive(text)
    if value > MAX_PUBLISH_RATE:
        raise argparse.ArgumentTypeError(f'{text!r}: must be <= {MAX_PUBLISH_RATE:g} Hz')
    return value

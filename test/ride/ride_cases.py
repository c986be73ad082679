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

"""Shared cases of the ride tests: the shipped corner and the tight solver settings."""

from pathlib import Path

from iscm_ros.parameters.corner import load_corner_file

REPO = Path(__file__).resolve().parents[2]
QUARTER_CAR = str(REPO / 'config' / 'quarter_car.yaml')
#: Tight solver settings for the self-checks (the defaults are for speed).
TIGHT = {'rtol': 1e-12, 'atol': (1e-14, 1e-13, 1e-12, 1e-11), 'method': 'DOP853'}


def shipped_corner():
    """Return the corner of config/quarter_car.yaml (that of config/macpherson.yaml)."""
    return load_corner_file(QUARTER_CAR)[0].corner

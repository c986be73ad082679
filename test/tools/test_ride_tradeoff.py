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

"""iscm-ride-tradeoff: the figures it prints are the plant's, and bad input is one line."""

import json
import os

from iscm_ros.tools.ride_tradeoff import main
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ISO = f'{REPO}/config/quarter_car_iso.yaml'


def test_a_skyhook_pays_off_against_a_soft_damper(capsys):
    assert main(['--params-file', ISO, '--duration', '4', '--dampers', '0.33',
                 '--bases', '0.33', '--gains', '4000', '--json']) == 0
    rows = json.loads(capsys.readouterr().out)
    passive, ideal, semi = rows
    assert passive['family'] == 'passive' and passive['gain'] == 0.0
    assert ideal['family'] == 'skyhook ideal on 0.33x damper'
    assert semi['family'] == 'skyhook semi-active on 0.33x damper'
    assert ideal['body_acceleration_rms'] < 0.85 * passive['body_acceleration_rms']
    assert semi['body_acceleration_rms'] < passive['body_acceleration_rms']
    for row in rows:
        assert row['tyre_load_ratio'] == pytest.approx(row['tyre_load_rms'] / 4354.1526,
                                                       rel=1e-6)


@pytest.mark.parametrize('args, fragment', [
    (['--duration', '0.5'], '--duration = 0.5 s: must be > 1.0'),
    (['--gains', 'x'], "'x': comma-separated numbers"),
    (['--dampers', '0'], '--dampers/--bases: scales must be > 0'),
])
def test_bad_input_is_one_line_and_status_2(capsys, args, fragment):
    assert main(['--params-file', ISO] + args) == 2
    error = capsys.readouterr().err
    assert error.count('\n') == 1 and fragment in error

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

"""The quarter_car bench rows (bench.sections.quarter_car): shape, judgement; a real run (slow)."""

from iscm_ros.tools.bench.sections.quarter_car import measure_ride, ride_rows
import pytest

# iscm_ros.tools.bench (the package this section lives in) imports ROS 2 at import time.
pytestmark = pytest.mark.ros


def test_rows_judge_the_target():
    data = {'cpu_s': 0.4, 'wall_s': 0.45, 'real_time_factor': 25.0, 'method': 'LSODA',
            'rtol': 1e-7}
    rows = ride_rows(data)
    assert [row['key'] for row in rows] == ['cpu_s', 'wall_s', 'real_time_factor']
    assert [row['pass'] for row in rows] == [True, None, True]
    slow = ride_rows(dict(data, cpu_s=0.6, real_time_factor=10.0 / 0.6))
    assert [row['pass'] for row in slow] == [False, None, False]


@pytest.mark.slow
def test_a_real_measurement_is_finite():
    data = measure_ride()
    assert 0.0 < data['cpu_s'] < 60.0 and data['segments'] == 1
    assert data['real_time_factor'] == pytest.approx(10.0 / data['cpu_s'])


def test_the_section_is_ready_to_be_a_bench_section():
    from iscm_ros.tools.bench.sections.quarter_car import SECTION
    from iscm_ros.tools.bench.section import Section
    assert isinstance(SECTION, Section) and SECTION.key == 'quarter_car' and SECTION.order == 55
    assert SECTION.errors({}) == []

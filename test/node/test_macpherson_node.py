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

"""macpherson_node over real DDS, in its own process: topics, values, errors, runtime, axle."""

import math
import os
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from iscm_ros.interface import (MACPHERSON_FLOAT_TOPICS, MACPHERSON_JOINT_NAMES,
                                MACPHERSON_NODE_NAME)
from iscm_ros.node.diagnostics import build_corner_status, RateStats
from iscm_ros.node.macpherson_node import corner_sample, is_publishable
from iscm_ros.parameters import ConfigError, load_parameter_file
from iscm_ros.parameters.macpherson_node import build_config, DEFAULT_HARDPOINTS, SPECS
from iscm_ros.suspension import HARDPOINT_NAMES
from lifecycle_client import assert_healthy
from macpherson_harness import (AMPLITUDE, assert_floats_are_the_library,
                                assert_joint_states_are_the_corner_on_the_shaker, CONFIG,
                                corner_node, executable, file_config, FREQUENCY, FRONT_AXLE,
                                LATCHED, matches_corner, OFFSET, shaker_phase, subscribe_all)
import pytest
from rclpy.qos import QoSProfile
from ros_harness import (get_parameters, Listener, REPO, run_node_to_exit, set_parameters,
                         stamp_ns)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from streams import assert_period
from visualization_msgs.msg import MarkerArray

pytestmark = pytest.mark.ros


# --- the parameter table (ROS-free) -----------------------------------------------------
def test_the_defaults_are_the_shipped_corner():
    values = load_parameter_file(CONFIG, node_name=MACPHERSON_NODE_NAME)
    for name in HARDPOINT_NAMES:
        assert values[f'hardpoints.{name}'] == DEFAULT_HARDPOINTS[name][0]
        assert SPECS[f'hardpoints.{name}'].default == DEFAULT_HARDPOINTS[name][0]
    for name in ('travel.bump', 'travel.rebound', 'publish_rate', 'marker_rate', 'frame_id',
                 'joint_names'):
        assert values[name] == SPECS[name].default, name
    config = build_config(values)
    assert (config.drive.offset, config.drive.amplitude, config.drive.frequency) == (
        OFFSET, AMPLITUDE, FREQUENCY)
    assert config.joint_names == MACPHERSON_JOINT_NAMES


@pytest.mark.parametrize('values, start', [
    ({'hardpoints.strut_bottom': [0.53, 0.82]}, 'hardpoints.strut_bottom = [0.53, 0.82] '
                                                'coincides with hardpoints.strut_top'),
    ({'hardpoints.strut_top': [0.5]}, 'hardpoints.strut_top = [0.5]: must be [y, z]'),
    ({'travel.bump': 0}, 'travel.bump = 0 (integer): must be a double'),
    ({'drive.amplitude': 0.1}, 'drive.offset = 0.0 m, drive.amplitude = 0.1 m'),
    ({'joint_names': ['a', 'a', 'b']}, "joint_names = ['a', 'a', 'b']"),
])
def test_bad_sets_are_refused_in_one_line(values, start):
    with pytest.raises(ConfigError) as error:
        build_config(values)
    assert str(error.value).startswith(start) and '\n' not in str(error.value)


def test_the_guard_refuses_non_finite_samples_and_missed_travel():
    config = file_config(CONFIG)
    corner = config.corner
    travel = 0.031
    sample = corner_sample(corner, corner.state(0.0).camber_angle,
                           corner.state_at_wheel_travel(travel), 0.2)
    assert is_publishable(sample, travel)
    assert not is_publishable(sample, travel + 1e-9)
    for field in sample._fields:
        assert not is_publishable(sample._replace(**{field: math.nan}), travel), field
        assert not is_publishable(sample._replace(**{field: math.inf}), travel), field


def test_diagnostics_levels():
    config = file_config(CONFIG)
    corner = config.corner
    sample = corner_sample(corner, corner.state(0.0).camber_angle,
                           corner.state_at_wheel_travel(0.0), 0.0)
    nan = math.nan
    steady = RateStats(100.0, 1.0, 100, 99.9, 1e-5, 1e-4, 2e-4, 0.005, 0)
    silent = RateStats(100.0, 1.0, 0, 0.0, nan, nan, nan, math.inf, 0)
    slow = steady._replace(achieved_rate=90.0)
    guarded = steady._replace(guarded=3)
    levels = {name: build_corner_status('n', 'h', config, stats, stats.guarded, last)
              for name, stats, last in (('steady', steady, sample), ('silent', silent, None),
                                        ('slow', slow, sample), ('guarded', guarded, sample))}
    assert levels['steady'].level == levels['steady'].OK
    assert levels['silent'].level == levels['silent'].ERROR
    assert levels['slow'].level == levels['guarded'].level == levels['slow'].WARN
    values = {pair.key: pair.value for pair in levels['steady'].values}
    assert float(values['travel margin to bump [m]']) == pytest.approx(
        corner.wheel_travel_range[1])
    assert values['wheel_travel [m]'] != 'n/a'
    assert {pair.key: pair.value for pair in levels['silent'].values}[
        'wheel_travel [m]'] == 'n/a'


# --- the node over DDS --------------------------------------------------------------------
def test_every_topic_arrives_and_equals_the_library(domain):
    namespace = '/corner'
    corner = file_config(CONFIG).corner
    with Listener(domain) as listener, corner_node(domain, namespace=namespace) as node:
        subscribe_all(listener, namespace)
        listener.subscribe('/diagnostics', DiagnosticArray)
        for topic in ('joint_states',) + MACPHERSON_FLOAT_TOPICS:
            assert listener.wait_for_messages(f'{namespace}/{topic}', 5), topic
        listener.clear()
        assert listener.wait_for_messages(f'{namespace}/joint_states', 150)
        assert listener.wait_for(lambda: any(
            status.hardware_id == f'{namespace}/{MACPHERSON_NODE_NAME}'
            for array in listener.received('/diagnostics') for status in array.status))
        # Markers are latched: a subscriber joining now gets the whole picture.
        listener.subscribe(f'{namespace}/mechanism_markers', MarkerArray, qos=LATCHED)
        markers = listener.wait_for_messages(f'{namespace}/mechanism_markers', 1)
        diagnostics = [status for array in listener.received('/diagnostics')
                       for status in array.status
                       if status.hardware_id == f'{namespace}/{MACPHERSON_NODE_NAME}']
        assert node.stop()[0] == 0
        # Every stream up to the end: the node has stopped, the last messages have landed.
        listener.wait_for(lambda: False, 0.5)
        joint_states = listener.received(f'{namespace}/joint_states')
        floats = {topic: [m.data for m in listener.received(f'{namespace}/{topic}')]
                  for topic in MACPHERSON_FLOAT_TOPICS}

    assert len(joint_states) >= 150
    stamps = [stamp_ns(m) for m in joint_states]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    assert_joint_states_are_the_corner_on_the_shaker(joint_states, corner)
    assert_floats_are_the_library(floats, joint_states, corner)
    travels = floats['wheel_travel']
    assert max(travels) > 0.5 * AMPLITUDE and min(travels) < -0.5 * AMPLITUDE  # it shakes

    ids = {marker.id for marker in markers[-1].markers}
    assert {0, 1, 10, 11, 12, 13, 14, 20, 21, 22, 23, 24} <= ids
    coordinates = [value for marker in markers[-1].markers for point in marker.points
                   for value in (point.x, point.y, point.z)]
    assert coordinates and all(math.isfinite(value) for value in coordinates)

    status = diagnostics[-1]
    values = {pair.key: pair.value for pair in status.values}
    design = corner.state(0.0)
    assert_healthy(status)
    assert values['design half_track [m]'] == f'{design.half_track:.9g}'
    assert values['design roll_center_height [m]'] == f'{design.roll_center_height:.9g}'
    assert values['guarded samples total'] == '0'
    assert float(values['travel margin to bump [m]']) >= 0.08 - AMPLITUDE - 1e-12
    # The period (publish_rate 100 Hz), lost and skipped ticks aside.
    assert_period(stamps, 0.01)


@pytest.mark.parametrize('section, start', [
    ('hardpoints:\n      lower_ball_joint: [0.230, 0.200]',
     'hardpoints.lower_ball_joint = [0.23, 0.2] coincides with hardpoints.lower_arm_inboard'),
    ('hardpoints:\n      strut_bottom: [0.530, 0.820]',
     'hardpoints.strut_bottom = [0.53, 0.82] coincides with hardpoints.strut_top'),
    ('travel:\n      bump: 0.5', 'travel.bump = 0.5 m: the corner reaches at most'),
    ('drive:\n      offset: 0.07', 'drive.offset = 0.07 m, drive.amplitude = 0.02 m'),
    ('travel:\n      rebound: 1', 'travel.rebound = 1 (integer): must be a double'),
])
def test_bad_parameter_files_give_one_line_and_exit_1(domain, tmp_path, section, start):
    path = tmp_path / 'bad.yaml'
    path.write_text(f'/**:\n  ros__parameters:\n    {section}\n')
    result = run_node_to_exit(domain, params_file=str(path), executable=executable())
    assert result.returncode == 1, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert f'invalid parameters: {start}' in lines[0]


def test_runtime_hardpoint_change_is_atomic(domain):
    old = file_config(CONFIG)
    # Strut top and bottom moved together 20 mm inboard: valid only as a pair.
    moved = {'hardpoints.strut_top': [0.51, 0.82], 'hardpoints.strut_bottom': [0.576, 0.405]}
    values = load_parameter_file(CONFIG, node_name=MACPHERSON_NODE_NAME)
    new = build_config({**values, **moved})
    new_camber = new.corner.state(0.0).camber_angle
    old_camber = old.corner.state(0.0).camber_angle
    node_name = f'/{MACPHERSON_NODE_NAME}'
    with Listener(domain) as listener, corner_node(domain) as node:
        listener.subscribe('/joint_states', JointState)
        assert listener.wait_for_messages('/joint_states', 5)
        # Invalid as a whole (the strut axis collapses): refused as a whole, in one line.
        refused = set_parameters(listener, node_name, {
            'hardpoints.strut_top': [0.51, 0.82], 'hardpoints.strut_bottom': [0.51, 0.82]},
            atomically=True)
        assert not refused[0].successful
        assert refused[0].reason.startswith('hardpoints.strut_bottom = [0.51, 0.82] coincides')
        assert '\n' not in refused[0].reason
        in_force = get_parameters(listener, node_name, list(moved))
        assert in_force == {name: values[name] for name in moved}
        listener.clear()
        assert all(matches_corner(m, old.corner, old_camber)
                   for m in listener.wait_for_messages('/joint_states', 20))
        # Valid as a whole: applied together from one tick on.
        accepted = set_parameters(listener, node_name, moved, atomically=True)
        assert accepted[0].successful, accepted[0].reason
        assert listener.wait_for(lambda: any(
            matches_corner(m, new.corner, new_camber)
            for m in listener.received('/joint_states')))
        listener.clear()
        after = listener.wait_for_messages('/joint_states', 30)
        assert node.stop()[0] == 0
    assert len(after) >= 30
    assert all(matches_corner(m, new.corner, new_camber) for m in after)
    assert not any(matches_corner(m, old.corner, old_camber) for m in after)


def test_front_axle_file_gives_two_mirrored_corners(domain):
    corners = {side: file_config(FRONT_AXLE, f'/front_{side}') for side in ('left', 'right')}
    left, right = corners['left'].corner, corners['right'].corner
    assert right.hardpoints == left.hardpoints.mirrored()
    assert (left.hardpoints.side, right.hardpoints.side) == ('left', 'right')
    assert corners['left'].drive == corners['right'].drive == file_config(CONFIG).drive
    nodes = {side: corner_node(domain, params_file=FRONT_AXLE, namespace=f'/front_{side}')
             for side in corners}
    with Listener(domain) as listener:
        for side in corners:
            subscribe_all(listener, f'/front_{side}')
            listener.subscribe(f'/front_{side}/mechanism_markers', MarkerArray, qos=LATCHED)
        for node in nodes.values():
            node.__enter__()
        try:
            for side in corners:
                assert listener.wait_for_messages(f'/front_{side}/joint_states', 100)
                assert listener.wait_for_messages(f'/front_{side}/mechanism_markers', 1)
        finally:
            for node in nodes.values():
                assert node.stop()[0] == 0
        listener.wait_for(lambda: False, 0.5)  # the last messages land
        received = {side: listener.received(f'/front_{side}/joint_states') for side in corners}
        floats = {side: {topic: [m.data for m in listener.received(f'/front_{side}/{topic}')]
                         for topic in MACPHERSON_FLOAT_TOPICS} for side in corners}
        markers = {side: listener.received(f'/front_{side}/mechanism_markers')[-1]
                   for side in corners}
    for side, config in corners.items():
        messages = received[side]
        assert len(messages) >= 100, side
        assert_joint_states_are_the_corner_on_the_shaker(messages, config.corner)
        assert_floats_are_the_library(floats[side], messages, config.corner)
        # Mirrored: the outputs mean the same on both sides (outboard half track).
        assert min(floats[side]['half_track']) > 0.7, side
        knuckle = next(m for m in markers[side].markers if m.id == 13)
        sign = 1.0 if side == 'left' else -1.0
        assert all(sign * point.y > 0.0 for point in knuckle.points), side


def test_sim_time_drives_the_shaker_exactly(domain):
    corner = file_config(CONFIG).corner
    start_ns, step_ns = 1000 * 1_000_000_000, 50_000_000
    with Listener(domain) as listener, corner_node(
            domain, namespace='/sim', parameters={'use_sim_time': True}) as node:
        subscription = listener.subscribe('/sim/joint_states', JointState)
        clock = listener.node.create_publisher(Clock, '/clock', QoSProfile(depth=10))
        assert listener.wait_for(lambda: subscription.get_publisher_count() > 0)
        assert listener.wait_for(lambda: clock.get_subscription_count() > 0)
        # No /clock yet: nothing is published.
        assert not listener.wait_for(lambda: listener.received('/sim/joint_states'), 3.0)
        # Step the clock until 50 samples arrived (a tick the listener lost costs a step).
        step, deadline = 0, time.monotonic() + 30.0
        while len(listener.received('/sim/joint_states')) < 50 and time.monotonic() < deadline:
            now_ns = start_ns + step * step_ns
            clock.publish(Clock(clock=Time(sec=now_ns // 1_000_000_000,
                                           nanosec=now_ns % 1_000_000_000)))
            step += 1
            listener.wait_for(lambda: False, 0.01)
        messages = listener.wait_for_messages('/sim/joint_states', 50)
        assert node.stop()[0] == 0
    assert 'waiting for /clock' in node.stderr + node.stdout
    assert len(messages) >= 50
    # Stamps are simulated times; the shaker starts at its offset at the first one.
    assert all(stamp_ns(m) >= start_ns and (stamp_ns(m) - start_ns) % step_ns == 0
               for m in messages)
    assert corner.state(messages[0].position[0]).wheel_travel == pytest.approx(OFFSET,
                                                                               abs=1e-12)
    assert_joint_states_are_the_corner_on_the_shaker(messages, corner)


def test_runtime_frequency_change_keeps_the_travel_continuous(domain, tmp_path):
    corner = file_config(CONFIG).corner
    path = tmp_path / 'typo.yaml'
    path.write_text(open(CONFIG, encoding='utf-8').read()
                    + '    hardpoints.strut_tp: [0.5, 0.8]\n')
    faster = 2.0 * FREQUENCY
    with Listener(domain) as listener, corner_node(domain, params_file=str(path)) as node:
        listener.subscribe('/joint_states', JointState)
        before = listener.wait_for_messages('/joint_states', 20)
        result = set_parameters(listener, f'/{MACPHERSON_NODE_NAME}',
                                {'drive.frequency': faster})
        assert result[0].successful, result[0].reason
        assert listener.wait_for(lambda: shaker_phase(
            listener.received('/joint_states')[-1], corner, faster)[1] is not None)
        listener.wait_for(lambda: False, 1.0)
        messages = listener.received('/joint_states')
        assert node.stop()[0] == 0
    assert ("unknown parameter 'hardpoints.strut_tp' ignored; did you mean "
            "'hardpoints.strut_top'?") in node.stderr + node.stdout
    assert_joint_states_are_the_corner_on_the_shaker(before, corner)
    # Every sample is on the old sine, then on the new one, with no jump between.
    frequencies = [FREQUENCY if shaker_phase(m, corner, FREQUENCY)[1] is not None else faster
                   for m in messages]
    switch = frequencies.index(faster)
    assert frequencies == [FREQUENCY] * switch + [faster] * (len(messages) - switch)
    assert_joint_states_are_the_corner_on_the_shaker(messages[:switch], corner)
    assert_joint_states_are_the_corner_on_the_shaker(messages[switch:], corner, faster)
    assert len(messages) - switch >= 50
    for earlier, later in zip(messages, messages[1:]):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        step = abs(shaker_phase(later, corner, faster)[0]
                   - shaker_phase(earlier, corner, faster)[0])
        assert step <= 2.0 * math.pi * faster * AMPLITUDE * dt * (1.0 + 1e-9) + 1e-12


def test_docs_list_every_parameter_and_readme_every_topic():
    text = open(os.path.join(REPO, 'docs', 'parameters.md'), encoding='utf-8').read()
    section = text.split('\n## macpherson_node', 1)[1].split('\n## ', 1)[0]
    for name, spec in SPECS.items():
        default = spec.default
        shown = ('[' + ', '.join(map(str, default)) + ']' if isinstance(default, list)
                 else str(default).lower() if isinstance(default, bool) else str(default))
        assert f'| `{name}` | ' in section and f'| `{shown}` |' in section, name
    text = open(os.path.join(REPO, 'README.md'), encoding='utf-8').read()
    section = text.split('### `macpherson_node`', 1)[1].split('\n## ', 1)[0]
    for topic in ('joint_states',) + MACPHERSON_FLOAT_TOPICS + ('mechanism_markers',):
        assert f'| `{topic}` | ' in section, topic

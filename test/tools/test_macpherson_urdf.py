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
Tests of the MacPherson URDF (iscm_ros.tools.macpherson_urdf), checked with yourdfpy.

yourdfpy is an independent URDF parser and forward-kinematics library: the loop
closes when the ball joint reached through the lower arm and the one reached
through the strut and knuckle land on the same point, for the joint values of
the corner library (those macpherson_node publishes).
"""

import math
import os
from pathlib import Path
import subprocess
import sys

from helpers import set_configuration
from iscm_ros.interface import MACPHERSON_JOINT_NAMES
from iscm_ros.parameters.corner import load_corner_file
from iscm_ros.parameters.macpherson_node import build_config
from iscm_ros.suspension import HARDPOINT_NAMES, Hardpoints, MacPhersonCorner, Travel
from iscm_ros.tools.macpherson_urdf import (BALL_JOINT_FROM_ARM, BALL_JOINT_FROM_STRUT,
                                            build_urdf, joint_ranges, KNUCKLE, main,
                                            strut_top_angle, WHEEL)
import numpy as np
import pytest
import ros_harness
from sensor_msgs.msg import JointState
import yourdfpy

pytestmark = pytest.mark.ros

CONFIG = os.path.join(ros_harness.REPO, 'config', 'macpherson.yaml')
TOLERANCE_M = 1e-9


def _design():
    return load_corner_file(CONFIG)[0].corner


def _mirrored(corner):
    return MacPhersonCorner(corner.hardpoints.mirrored(), corner.travel)


def _zero_offset():
    """Build the textbook strut: the ball joint on the strut axis (slider_offset = 0)."""
    corner = MacPhersonCorner(Hardpoints((0.23, 0.2), (0.675, 0.165), (0.53, 0.82),
                                         (0.577125, 0.607125), (0.7413, 0.3), (0.745, 0.0)),
                              Travel(0.06, 0.06))
    assert corner.slider_offset < 1e-9
    return corner


CORNERS = {'left': _design, 'right': lambda: _mirrored(_design()), 'zero_offset': _zero_offset,
           'zero_offset_right': lambda: _mirrored(_zero_offset())}


def _load(text, tmp_path, name='macpherson.urdf'):
    path = Path(tmp_path) / name
    path.write_text(text, encoding='utf-8')
    return yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)


def _joints(corner, angles):
    """Joint positions as macpherson_node publishes them, from the library's states."""
    states = corner.states(angles)
    design_camber = corner.state(0.0).camber_angle
    return np.column_stack([states['lower_arm_angle'], design_camber - states['camber_angle'],
                            states['strut_length']])


def _frame(model, link, root='base_link'):
    return model.get_transform(link, root)[:3, 3]


def _gap(model, names, position, root='base_link'):
    set_configuration(model, dict(zip(names, position)))
    return float(np.linalg.norm(_frame(model, BALL_JOINT_FROM_ARM, root)
                                - _frame(model, BALL_JOINT_FROM_STRUT, root)))


def _travel_angles(corner, count=201):
    low, high = corner.lower_arm_angle_range
    return np.concatenate([np.linspace(low, high, count), [0.0]])


@pytest.mark.parametrize('make_corner', CORNERS.values(), ids=CORNERS.keys())
def test_loop_closes_over_the_travel_range(make_corner, tmp_path):
    corner = make_corner()
    model = _load(build_urdf(corner), tmp_path)
    assert model.validate(), model.errors
    assert model.base_link == 'base_link'
    assert sorted(model.actuated_joint_names) == sorted(MACPHERSON_JOINT_NAMES)
    angles = _travel_angles(corner)
    worst = 0.0
    for angle, position in zip(angles, _joints(corner, angles)):
        worst = max(worst, _gap(model, MACPHERSON_JOINT_NAMES, position))
        points = corner.points(float(angle))
        for link, expected in ((BALL_JOINT_FROM_ARM, points.lower_ball_joint),
                               (KNUCKLE, points.strut_bottom), (WHEEL, points.wheel_center)):
            frame = _frame(model, link)
            assert frame[0] == 0.0
            assert np.linalg.norm(frame[1:] - expected) < TOLERANCE_M, link
    assert worst < TOLERANCE_M


@pytest.mark.parametrize('make_corner', CORNERS.values(), ids=CORNERS.keys())
def test_strut_top_joint_is_the_knuckle_rotation(make_corner):
    """The strut's own rotation about C (from the points) is design camber - camber."""
    corner = make_corner()
    angles = _travel_angles(corner, 41)
    turns = [strut_top_angle(corner, corner.points(float(a))) for a in angles]
    assert np.allclose(turns, _joints(corner, angles)[:, 1], atol=1e-12, rtol=0.0)
    assert max(abs(t) for t in turns) > 1e-3  # the strut really turns over the travel


@pytest.mark.parametrize('make_corner', CORNERS.values(), ids=CORNERS.keys())
def test_wrong_signs_open_the_loop(make_corner, tmp_path):
    corner = make_corner()
    text = build_urdf(corner)
    model = _load(text, tmp_path)
    low, high = corner.lower_arm_angle_range
    angles = np.array([low, 0.5 * low, 0.5 * high, high])
    for position in _joints(corner, angles):
        assert _gap(model, MACPHERSON_JOINT_NAMES, position) < TOLERANCE_M
        for flip in ([-1.0, 1.0, 1.0], [1.0, -1.0, 1.0]):
            assert _gap(model, MACPHERSON_JOINT_NAMES, position * flip) > 1e-4
        swapped = [position[0], position[1], position[2] + 1e-3]
        assert _gap(model, MACPHERSON_JOINT_NAMES, swapped) > 5e-4
    # Both revolute axes must be (side, 0, 0): the other side's axes open the loop.
    side_axis = '<axis xyz="1.0 0.0 0.0" />' if corner.side > 0 else \
        '<axis xyz="-1.0 0.0 0.0" />'
    other_axis = '<axis xyz="-1.0 0.0 0.0" />' if corner.side > 0 else \
        '<axis xyz="1.0 0.0 0.0" />'
    assert text.count(side_axis) == 2
    wrong = _load(text.replace(side_axis, other_axis), tmp_path, 'wrong.urdf')
    assert _gap(wrong, MACPHERSON_JOINT_NAMES, _joints(corner, np.array([high]))[0]) > 1e-4


def test_right_corner_is_the_mirror_image(tmp_path):
    left = _design()
    right = _mirrored(left)
    left_model = _load(build_urdf(left), tmp_path, 'left.urdf')
    right_model = _load(build_urdf(right), tmp_path, 'right.urdf')
    angles = _travel_angles(left, 11)
    assert np.allclose(_joints(left, angles), _joints(right, angles), atol=1e-12)
    for position in _joints(left, angles):
        for model in (left_model, right_model):
            set_configuration(model, dict(zip(MACPHERSON_JOINT_NAMES, position)))
        for link in (BALL_JOINT_FROM_STRUT, KNUCKLE, WHEEL):
            one, other = _frame(left_model, link), _frame(right_model, link)
            assert np.allclose(one, other * [1.0, -1.0, 1.0], atol=1e-12), link


def test_joint_types_limits_and_inertials(tmp_path):
    corner = _design()
    model = _load(build_urdf(corner), tmp_path)
    joints = model.joint_map
    arm, top, strut = MACPHERSON_JOINT_NAMES
    assert (joints[arm].type, joints[top].type, joints[strut].type) == (
        'revolute', 'revolute', 'prismatic')
    hardpoints = corner.hardpoints
    assert np.allclose(joints[arm].origin[:3, 3], [0.0, *hardpoints.lower_arm_inboard])
    assert np.allclose(joints[top].origin[:3, 3], [0.0, *hardpoints.strut_top])
    axis = np.subtract(hardpoints.strut_bottom, hardpoints.strut_top)
    assert np.allclose(joints[strut].axis, [0.0, *(axis / np.linalg.norm(axis))])
    for name, (low, high) in zip(MACPHERSON_JOINT_NAMES, joint_ranges(corner)):
        assert joints[name].mimic is None
        limit = joints[name].limit
        assert limit.lower < low < high < limit.upper
        assert limit.upper - high < 0.05 * (high - low)
    assert joint_ranges(corner)[2] == corner.strut_length_range
    for link in model.link_map.values():
        if link.name == 'base_link' or not link.visuals:
            continue
        assert link.inertial is not None and link.inertial.mass > 0.0, link.name
        assert np.all(np.diag(link.inertial.inertia) > 0.0), link.name
    assert model.link_map['base_link'].inertial is None  # KDL ignores a root inertia
    for link in ('base_link', 'lower_arm', 'strut_top', KNUCKLE, WHEEL):
        assert model.link_map[link].visuals, link
    cylinder = model.link_map[WHEEL].visuals[0].geometry.cylinder
    radius = math.dist(hardpoints.wheel_center, hardpoints.contact_patch)
    assert cylinder.radius == pytest.approx(radius)


def test_custom_names_and_frame(tmp_path):
    corner = _design()
    names = ('arm', 'top', 'rod')
    model = _load(build_urdf(corner, names, name='corner', frame_id='chassis'), tmp_path)
    assert model.robot.name == 'corner'
    assert model.base_link == 'chassis'
    position = _joints(corner, np.array([corner.lower_arm_angle_range[1]]))[0]
    assert _gap(model, names, position, 'chassis') < TOLERANCE_M


def test_cli_params_file_namespace_and_output(tmp_path, capsys):
    params = tmp_path / 'params.yaml'
    params.write_text(Path(CONFIG).read_text(encoding='utf-8') + (
        '/front/right/macpherson_node:\n  ros__parameters:\n'
        '    joint_names: [a, b, c]\n    frame_id: chassis\n'), encoding='utf-8')
    output = tmp_path / 'out.urdf'
    corner = _design()
    assert main(['--params-file', str(params), '--output', str(output)]) == 0
    assert output.read_text(encoding='utf-8') == build_urdf(corner)
    assert main(['--params-file', str(params), '--namespace', 'front/right']) == 0
    assert capsys.readouterr().out == build_urdf(corner, ('a', 'b', 'c'), frame_id='chassis')
    assert main([]) == 0  # the node's defaults: the same compact-car corner
    assert capsys.readouterr().out == build_urdf(build_config({}).corner)


@pytest.mark.parametrize('content, fragment', [
    ('/**:\n  ros__parameters:\n    hardpoints:\n      strut_bottom: [0.53, 0.82]\n',
     'hardpoints.strut_bottom'),
    ('/**:\n  ros__parameters:\n    travel:\n      bump: 1\n', 'travel.bump'),
    ('[unclosed\n', 'not valid YAML'),
])
def test_cli_bad_parameter_file_exits_2_with_one_line(tmp_path, capsys, content, fragment):
    params = tmp_path / 'bad.yaml'
    params.write_text(content, encoding='utf-8')
    assert main(['--params-file', str(params)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err.count('\n') == 1 and fragment in captured.err, captured.err
    assert main(['--params-file', str(tmp_path / 'missing.yaml')]) == 2
    assert main(['--output', str(tmp_path / 'no' / 'such' / 'dir.urdf')]) == 2
    assert 'cannot write' in capsys.readouterr().err


def test_cli_as_module():
    result = subprocess.run([sys.executable, '-m', 'iscm_ros.tools.macpherson_urdf',
                             '--params-file', CONFIG], capture_output=True, text=True,
                            timeout=60, cwd=ros_harness.REPO)
    assert result.returncode == 0, result.stderr
    assert result.stdout == build_urdf(_design())


@pytest.mark.slow
@pytest.mark.parametrize('mirror', [False, True], ids=['left', 'right'])
def test_node_joint_states_close_the_urdf_loop(mirror, tmp_path):
    corner = _design()
    params = CONFIG
    if mirror:
        corner = _mirrored(corner)
        params = str(tmp_path / 'right.yaml')
        Path(params).write_text('/**:\n  ros__parameters:\n    hardpoints:\n' + ''.join(
            f'      {name}: {list(getattr(corner.hardpoints, name))!r}\n'
            for name in HARDPOINT_NAMES), encoding='utf-8')
    model = _load(build_urdf(corner), tmp_path)
    domain = ros_harness.random_domain_id()
    count = 300
    with ros_harness.NodeProcess(
            domain, params_file=params,
            parameters={'publish_rate': 200.0, 'drive.amplitude': 0.06, 'drive.frequency': 2.0},
            executable=[sys.executable, '-m', 'iscm_ros.node.macpherson_node']) as node:
        with ros_harness.Listener(domain) as listener:
            listener.subscribe('joint_states', JointState)
            messages = listener.wait_for_messages('joint_states', count, timeout=30.0)
        node.stop()
    assert len(messages) >= count, node.stderr
    worst = 0.0
    arm_angles = set()
    for message in messages:
        assert tuple(message.name) == MACPHERSON_JOINT_NAMES
        arm_angles.add(round(message.position[0], 3))
        worst = max(worst, _gap(model, message.name, message.position))
    assert worst < TOLERANCE_M
    assert len(arm_angles) > 50  # the arm really moved through its travel

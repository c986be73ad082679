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
Tests of the URDF model (iscm_ros.tools.urdf), checked with yourdfpy.

yourdfpy is an independent URDF parser and forward-kinematics library: the
loop closes when the crank tip (base -> crank) and the coupler tip
(base -> slider -> block -> coupler) land on the same point.
"""

import math
from pathlib import Path
import subprocess
import sys

from helpers import set_configuration
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.tools.urdf import build_urdf, coupler_limits, COUPLER_TIP, CRANK_TIP, main
import numpy as np
import pytest
import ros_harness
from sensor_msgs.msg import JointState
import yourdfpy

pytestmark = pytest.mark.ros

TOLERANCE_M = 1e-9
DEFAULT_JOINTS = ('crank_joint', 'slider_joint', 'coupler_joint')
GEOMETRIES = [
    Geometry(0.030, 0.010, 0.005, 'positive'),
    Geometry(0.030, 0.010, 0.005, 'negative'),
    Geometry(0.010, 0.030, 0.005, 'positive'),   # L2 > L1: the slider turns fully
    Geometry(0.010, 0.030, 0.019, 'negative'),
    Geometry(2.0, 0.5, 1.49, 'positive'),        # L4 close to |L1 - L2|
    Geometry(0.004, 0.0041, 0.00005, 'negative'),  # L1 ~ L2, tiny offset
]


def _load(text, tmp_path, name='iscm.urdf'):
    path = Path(tmp_path) / name
    path.write_text(text, encoding='utf-8')
    return yourdfpy.URDF.load(str(path), load_meshes=False, build_collision_scene_graph=False)


def _tips(model, configuration, root='base_link'):
    set_configuration(model, configuration)
    crank_tip = model.get_transform(CRANK_TIP, root)[:3, 3]
    coupler_tip = model.get_transform(COUPLER_TIP, root)[:3, 3]
    return crank_tip, coupler_tip


@pytest.mark.parametrize('geometry', GEOMETRIES, ids=lambda g: f'{g}')
def test_loop_closes_in_forward_kinematics(geometry, tmp_path):
    model = _load(build_urdf(geometry), tmp_path)
    assert model.validate(), model.errors
    assert model.base_link == 'base_link'
    assert sorted(model.actuated_joint_names) == sorted(DEFAULT_JOINTS)
    angles = np.concatenate([np.linspace(-math.pi, math.pi, 361), [0.0, math.pi, 1e-12]])
    worst = 0.0
    for angle in angles:
        state = solve_state(geometry, float(angle), 15.0, 0.0)
        crank_tip, coupler_tip = _tips(model, {
            'crank_joint': state.crank_angle,
            'slider_joint': state.slider_angle,
            'coupler_joint': state.coupler_length})
        expected = geometry.crank_length * np.array([math.cos(angle), math.sin(angle), 0.0])
        assert np.linalg.norm(crank_tip - expected) < TOLERANCE_M
        worst = max(worst, float(np.linalg.norm(crank_tip - coupler_tip)))
    assert worst < TOLERANCE_M


@pytest.mark.parametrize('geometry', GEOMETRIES[:3], ids=lambda g: f'{g}')
def test_block_frame_points_along_the_coupler(geometry, tmp_path):
    model = _load(build_urdf(geometry), tmp_path)
    state = solve_state(geometry, 0.9)
    set_configuration(model, {'crank_joint': state.crank_angle,
                              'slider_joint': state.slider_angle,
                              'coupler_joint': state.coupler_length})
    block = model.get_transform('slider_block', 'base_link')
    tip = model.get_transform(COUPLER_TIP, 'base_link')[:3, 3]
    theta4 = state.slider_angle
    b_point = np.array([geometry.ground_length + geometry.slider_offset * math.cos(theta4),
                        geometry.slider_offset * math.sin(theta4), 0.0])
    assert np.allclose(block[:3, 3], b_point, atol=TOLERANCE_M)
    direction = (tip - b_point) / np.linalg.norm(tip - b_point)
    assert np.allclose(block[:3, 0], direction, atol=1e-9)
    # The coupler is perpendicular to the slider arm, turned by s * 90 deg.
    theta3 = theta4 + geometry.branch_sign * 0.5 * math.pi
    assert np.allclose(direction[:2], [math.cos(theta3), math.sin(theta3)], atol=1e-9)


def test_joint_types_limits_and_inertials(tmp_path):
    geometry = GEOMETRIES[0]
    model = _load(build_urdf(geometry), tmp_path)
    joints = model.joint_map
    assert joints['crank_joint'].type == 'continuous'
    assert joints['slider_joint'].type == 'continuous'
    assert joints['coupler_joint'].type == 'prismatic'
    assert np.allclose(joints['crank_joint'].origin[:3, 3], [0.0, 0.0, 0.0])
    assert np.allclose(joints['slider_joint'].origin[:3, 3], [geometry.ground_length, 0, 0])
    for name in DEFAULT_JOINTS:
        assert joints[name].mimic is None
        assert joints[name].limit.velocity > 0.0
    low, high = coupler_limits(geometry)
    limit = joints['coupler_joint'].limit
    assert (limit.lower, limit.upper) == pytest.approx((low, high))
    assert 0.0 <= low < geometry.min_coupler_length < geometry.max_coupler_length < high
    assert high - geometry.max_coupler_length < 0.05 * geometry.max_coupler_length
    for joint in ('crank_joint', 'slider_joint'):
        assert joints[joint].limit.lower <= -math.pi + 1e-12
        assert joints[joint].limit.upper >= math.pi - 1e-12
    for link in model.link_map.values():
        if link.name in ('base_link', CRANK_TIP):
            continue
        assert link.inertial is not None and link.inertial.mass > 0.0, link.name
        assert np.all(np.diag(link.inertial.inertia) > 0.0), link.name
    assert model.link_map['base_link'].inertial is None  # KDL ignores a root inertia
    for link in ('base_link', 'crank_link', 'slider_link', 'slider_block', COUPLER_TIP):
        assert model.link_map[link].visuals, link


def test_custom_names_and_frame(tmp_path):
    geometry = GEOMETRIES[2]
    names = ('theta2', 'theta4', 'l3')
    text = build_urdf(geometry, names, name='bench', frame_id='iscm_base')
    model = _load(text, tmp_path)
    assert model.robot.name == 'bench'
    assert model.base_link == 'iscm_base'
    state = solve_state(geometry, 2.0)
    crank_tip, coupler_tip = _tips(model, dict(zip(names, (
        state.crank_angle, state.slider_angle, state.coupler_length))), 'iscm_base')
    assert np.linalg.norm(crank_tip - coupler_tip) < TOLERANCE_M


def test_cli_params_file_and_output(tmp_path, capsys):
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    ground_length: 0.02\n'
                      '    crank_length: 0.05\n    slider_offset: 0.01\n'
                      '    assembly_branch: negative\n'
                      '    joint_names: [a, b, c]\n', encoding='utf-8')
    output = tmp_path / 'out.urdf'
    assert main(['--params-file', str(params), '--output', str(output)]) == 0
    geometry = Geometry(0.02, 0.05, 0.01, 'negative')
    assert output.read_text(encoding='utf-8') == build_urdf(geometry, ('a', 'b', 'c'))
    assert main(['--params-file', str(params)]) == 0
    assert capsys.readouterr().out == build_urdf(geometry, ('a', 'b', 'c'))


@pytest.mark.parametrize('content, fragment', [
    ('/**:\n  ros__parameters:\n    slider_offset: 0.5\n', 'slider_offset'),
    ('/**:\n  ros__parameters:\n    ground_length: 3\n', 'must be a double'),
    ('[unclosed\n', 'not valid YAML'),
])
def test_cli_bad_parameter_file_exits_2_with_one_line(tmp_path, capsys, content, fragment):
    params = tmp_path / 'bad.yaml'
    params.write_text(content, encoding='utf-8')
    assert main(['--params-file', str(params)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err.count('\n') == 1 and fragment in captured.err
    assert main(['--params-file', str(tmp_path / 'missing.yaml')]) == 2
    assert main(['--output', str(tmp_path / 'no' / 'such' / 'dir.urdf')]) == 2
    assert 'cannot write' in capsys.readouterr().err


def test_cli_as_module(tmp_path):
    result = subprocess.run([sys.executable, '-m', 'iscm_ros.tools.urdf'], capture_output=True,
                            text=True, timeout=60, cwd=ros_harness.REPO)
    assert result.returncode == 0, result.stderr
    assert result.stdout == build_urdf(Geometry())


NODE_CASES = [
    ({}, DEFAULT_JOINTS, 'base_link'),
    ({'assembly_branch': 'negative', 'joint_names': ['j_crank', 'j_slider', 'j_coupler']},
     ('j_crank', 'j_slider', 'j_coupler'), 'base_link'),
    ({'ground_length': 0.01, 'crank_length': 0.03, 'slider_offset': 0.005,
      'frame_id': 'ground'}, DEFAULT_JOINTS, 'ground'),
]


@pytest.mark.slow
@pytest.mark.parametrize('overrides, joint_names, frame_id', NODE_CASES)
def test_node_joint_states_close_the_urdf_loop(overrides, joint_names, frame_id, tmp_path):
    values = {'ground_length': 0.030, 'crank_length': 0.010, 'slider_offset': 0.005,
              'assembly_branch': 'positive', 'publish_rate': 200.0, 'crank_velocity': 23.0}
    values.update(overrides)
    geometry = Geometry(values['ground_length'], values['crank_length'],
                        values['slider_offset'], values['assembly_branch'])
    model = _load(build_urdf(geometry, joint_names, frame_id=frame_id), tmp_path)
    domain = ros_harness.random_domain_id()
    count = 300
    with ros_harness.NodeProcess(domain, parameters=values) as node:
        with ros_harness.Listener(domain) as listener:
            listener.subscribe('joint_states', JointState)
            messages = listener.wait_for_messages('joint_states', count, timeout=30.0)
        node.stop()
    assert len(messages) >= count, node.stderr
    worst = 0.0
    crank_angles = set()
    for message in messages:
        assert tuple(message.name) == joint_names
        crank_angles.add(round(message.position[0], 3))
        crank_tip, coupler_tip = _tips(model, dict(zip(message.name, message.position)),
                                       frame_id)
        worst = max(worst, float(np.linalg.norm(crank_tip - coupler_tip)))
    assert worst < TOLERANCE_M
    assert len(crank_angles) > 100  # the crank really turned through many angles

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
macpherson_node's ``drive.mode: road`` over real DDS, the node in its own process.

The plant is started managed and activated once the test's subscriptions are matched,
so its first sample (plant time 0, at rest) is received: sample k is stamped k ride.step
after it.  Without a command it reproduces the library's converged history (bump with
lift-off and landing), and starts again from rest after a managed cleanup and
configure; a constant command moves the rest to the library's equilibrium and is dropped
after ride.command_timeout; clamping, semi-active and refusals; the skyhook loop
(iscm-skyhook, a third process) lowers the body acceleration RMS.
"""

import contextlib
import math
import os
import shutil
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from iscm_ros.interface import MACPHERSON_RIDE_TOPICS
from iscm_ros.parameters import load_parameter_file
from iscm_ros.parameters.corner import build_corner_config
from iscm_ros.ride import (build_ride_parameters, build_road, QuarterCar, RideIntegrator,
                           simulate, static_equilibrium)
from lifecycle_client import change_state, wait_until_quiet
from lifecycle_msgs.msg import Transition
from macpherson_harness import corner_node
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import (get_parameters, Listener, NodeProcess, REPO, run_node_to_exit,
                         set_parameters, stamp_ns)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = [pytest.mark.ros, pytest.mark.slow]

QUARTER_CAR = os.path.join(REPO, 'config', 'quarter_car.yaml')
NODE = '/macpherson_node'
STEP = 0.001
STEP_NS = 1_000_000
#: Four steps a sample: what a loaded 2-core test machine keeps up with.
PUBLISH_RATE = 250.0
TIGHT = {'rtol': 1e-10, 'atol': [1e-12] * 4}
STATUS_NAME = 'macpherson_node: corner kinematics'
#: A bump at 20 m/s that throws the wheel off the road (lift-off, landing).
BUMP = {'road.profile': 'bump', 'road.height': 0.05, 'road.length': 0.5,
        'road.speed': 20.0, 'road.start': 0.3}
#: A softer passive damper: where a skyhook pays off.
SOFT = {'damper.bump': 500.0, 'damper.rebound': 1000.0}
ISO = {'road.profile': 'iso8608', 'road.iso_class': 'C', 'road.speed': 20.0, 'road.seed': 1}


def road_node(domain, managed=True, **parameters):
    parameters = {'drive.mode': 'road', 'publish_rate': PUBLISH_RATE, 'marker_rate': 0.0,
                  'managed': managed, **parameters}
    return corner_node(domain, params_file=QUARTER_CAR, parameters=parameters)


def model_of(**parameters):
    values = load_parameter_file(QUARTER_CAR, node_name='macpherson_node')
    values.update(parameters)
    ride = build_ride_parameters(values)
    return QuarterCar(build_corner_config(values).corner, ride.quarter_car), ride


def subscribe(listener):
    listener.subscribe('/joint_states', JointState)
    for topic in MACPHERSON_RIDE_TOPICS + ('strut_velocity', 'strut_length'):
        listener.subscribe(f'/{topic}', Float64)
    listener.subscribe('/diagnostics', DiagnosticArray)


def activate(listener):
    """Bring the node up: configure, wait for its topics to match, then go active."""
    assert change_state(listener, NODE, Transition.TRANSITION_CONFIGURE)
    assert listener.wait_for(lambda: all(
        listener.node.count_publishers(f'/{topic}') >= 1
        for topic in ('joint_states',) + MACPHERSON_RIDE_TOPICS))
    time.sleep(1.0)  # discovery: both sides matched
    assert change_state(listener, NODE, Transition.TRANSITION_ACTIVATE)


def floats(listener, topic):
    return np.array([m.data for m in listener.received(f'/{topic}')])


def status_values(listener):
    """Return the last road-mode status as (level, message, values)."""
    for array in reversed(listener.received('/diagnostics')):
        for status in array.status:
            values = {v.key: v.value for v in status.values}
            if status.name == STATUS_NAME and 'ride time [s]' in values:
                return status.level, status.message, values
    return None


def wait_status(listener, condition, timeout=10.0):
    listener.clear()
    assert listener.wait_for(lambda: (s := status_values(listener)) is not None
                             and condition(*s), timeout), status_values(listener)
    return status_values(listener)


def grid_indices(messages):
    stamps = np.array([stamp_ns(m) for m in messages])
    offsets = stamps - stamps[0]
    assert np.all(offsets % STEP_NS == 0)
    return offsets // STEP_NS


def test_no_command_reproduces_the_library_history_with_lift_off(domain):
    model, ride = model_of(**BUMP)
    road = build_road(ride.road)
    with Listener(domain) as listener, road_node(domain, **BUMP) as node:
        subscribe(listener)
        activate(listener)
        assert listener.wait_for(lambda: len(listener.received('/joint_states')) > 0 and (
            (stamp_ns(listener.received('/joint_states')[-1])
             - stamp_ns(listener.received('/joint_states')[0])) * 1e-9 > 1.2), 30.0)
        time.sleep(0.2)
        messages = listener.received('/joint_states')
        heave, tyre = floats(listener, 'body_heave'), floats(listener, 'tyre_force')
        assert node.stop()[0] == 0
    history = simulate(model, road, 1.3, 1.0 / STEP, integrator=RideIntegrator(model, **TIGHT))
    indices = grid_indices(messages)
    indices, messages = indices[indices < history.time.size], [
        m for m, k in zip(messages, indices) if k < history.time.size]
    rest = static_equilibrium(model)
    # The first received sample is plant time 0: the car at rest on the road.
    assert messages[0].position[2] == pytest.approx(rest.strut_length, abs=1e-12)
    strut = np.array([m.position[2] for m in messages])
    assert len(messages) > 100  # of 325 (a loaded machine skips ticks, never steps)
    assert np.max(np.abs(strut - history.strut_length[indices])) < 1e-6
    # The Float64 topics are the same ticks, in order, all received (reliable, from k = 0).
    count = min(len(heave), len(tyre), len(indices))
    assert count > 100
    assert np.max(np.abs(heave[:count] - history.body_heave[indices[:count]])) < 1e-6
    assert np.max(np.abs(tyre[:count] - history.tyre_force[indices[:count]])) < \
        1e-6 * model.parameters.tyre_rate
    assert np.min(history.tyre_force) == 0.0 and np.min(tyre) == 0.0  # off the road
    assert np.all(np.isfinite(heave)) and np.all(np.isfinite(tyre))


def test_a_managed_restart_starts_again_from_the_static_equilibrium(domain):
    # configure -> activate -> deactivate -> cleanup -> configure -> activate: cleanup
    # drops the plant, so the second configure starts a new one at rest (plant time 0).
    model, _ = model_of(**BUMP)
    rest = static_equilibrium(model)
    ride_topics = [f'/{topic}' for topic in MACPHERSON_RIDE_TOPICS]

    def run_past_the_bump():
        activate(listener)
        assert listener.wait_for(lambda: len(listener.received('/joint_states')) > 0 and (
            (stamp_ns(listener.received('/joint_states')[-1])
             - stamp_ns(listener.received('/joint_states')[0])) * 1e-9 > 0.5), 30.0)
        assert change_state(listener, NODE, Transition.TRANSITION_DEACTIVATE)
        wait_until_quiet(listener, ['/joint_states'] + ride_topics)
        heave, tyre = floats(listener, 'body_heave'), floats(listener, 'tyre_force')
        published = {topic: floats(listener, topic[1:]) for topic in ride_topics}
        assert change_state(listener, NODE, Transition.TRANSITION_CLEANUP)
        listener.clear()
        return heave, tyre, published

    with Listener(domain) as listener, road_node(domain, **BUMP) as node:
        subscribe(listener)
        runs = [run_past_the_bump(), run_past_the_bump()]
        assert node.stop()[0] == 0
    for heave, tyre, published in runs:
        # Each run's first sample is a new plant at rest, whatever the last one did.
        assert heave[0] == pytest.approx(rest.body_heave, abs=1e-12)
        assert tyre[0] == pytest.approx(rest.tyre_force, rel=1e-9)
        assert np.max(np.abs(heave - rest.body_heave)) > 1e-3  # over the bump: moved
        for topic, values in published.items():  # (a loaded host may skip ticks: no count)
            assert values.size > 0 and np.all(np.isfinite(values)), topic


def command_publisher(listener, topic='/strut_force_command'):
    publisher = listener.node.create_publisher(
        Float64, topic, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    assert listener.wait_for(lambda: publisher.get_subscription_count() > 0)
    return publisher


def send_for(publisher, value, seconds, period=0.01):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        publisher.publish(Float64(data=value))
        time.sleep(period)


def send_until(listener, publisher, value, condition, timeout=10.0):
    """Send ``value`` at 100 Hz until a road status meets ``condition``; return it."""
    listener.clear()
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        publisher.publish(Float64(data=value))
        status = status_values(listener)
        if status is not None and condition(*status):
            return status
        time.sleep(0.01)
    raise AssertionError(f'no status met the condition: {status_values(listener)}')


def test_a_constant_command_moves_the_rest_then_times_out(domain):
    # (A 1 s timeout: a sender on a loaded machine may pause for more than 0.1 s.)
    heavy = {'damper.bump': 8000.0, 'damper.rebound': 8000.0, 'ride.command_timeout': 1.0}
    model, _ = model_of(**heavy)
    force = 1500.0
    passive, pushed = static_equilibrium(model), static_equilibrium(model, 0.0, force)
    with Listener(domain) as listener, road_node(domain, managed=False, **heavy) as node:
        subscribe(listener)
        publisher = command_publisher(listener)
        send_for(publisher, force, 5.0)
        listener.clear()
        send_for(publisher, force, 0.5)
        heave = floats(listener, 'body_heave')
        level, message, values = status_values(listener) or wait_status(
            listener, lambda *s: True)
        # Stop sending: after ride.command_timeout (0.1 s) the force drops to 0 (WARN).
        level, message, values = wait_status(
            listener, lambda level, message, values: 'timed out' in message)
        assert level in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR)
        assert 'strut_force_command timed out' in message
        assert 'ride.command_timeout = 1.0 s' in message
        assert float(values['applied strut force [N]']) == 0.0
        time.sleep(5.0)
        listener.clear()
        time.sleep(0.3)
        after = floats(listener, 'body_heave')
        assert node.stop()[0] == 0
    assert pushed.body_heave - passive.body_heave > 5e-3
    assert np.max(np.abs(heave - pushed.body_heave)) < 2e-5
    assert np.max(np.abs(after - passive.body_heave)) < 2e-5
    assert int(values['strut_force_command accepted']) > 100


def command_subscriptions(listener):
    """Return the endpoint gids of the node's strut_force_command subscriptions."""
    return sorted(bytes(info.endpoint_gid) for info in
                  listener.node.get_subscriptions_info_by_topic('/strut_force_command'))


def test_a_publish_rate_change_retimes_the_ticks_and_keeps_the_inputs(domain):
    with Listener(domain) as listener, road_node(domain, managed=False) as node:
        subscribe(listener)
        assert listener.wait_for_messages('/joint_states', 100)
        assert listener.wait_for(lambda: command_subscriptions(listener), 10.0)
        before = command_subscriptions(listener)
        assert set_parameters(listener, NODE, {'publish_rate': 100.0})[0].successful
        changed_ns = time.time_ns()
        listener.clear()
        assert listener.wait_for(lambda: len([
            m for m in listener.received('/joint_states')
            if stamp_ns(m) > changed_ns + 300_000_000]) >= 50, 20.0)
        after = command_subscriptions(listener)
        messages = [m for m in listener.received('/joint_states')
                    if stamp_ns(m) > changed_ns + 300_000_000]
        assert node.stop()[0] == 0
    # The same subscription (a new one would have a new gid, and be undiscovered a while).
    assert after == before and len(before) == 1, (before, after)
    # The plant goes on on its step grid, at the new rate: 10 steps a sample (median).
    indices = grid_indices(messages)
    assert np.all(np.diff(indices) > 0)
    assert np.median(np.diff(indices)) == 10, np.diff(indices)[:40]


def test_semi_active_clamping_and_refusals(domain):
    model, _ = model_of()
    rest = static_equilibrium(model)
    with Listener(domain) as listener, road_node(
            domain, managed=False, **{'ride.max_force': 1000.0, 'ride.semi_active': True}) \
            as node:
        subscribe(listener)
        publisher = command_publisher(listener)
        # Semi-active at rest on a flat road: the strut does not move, so a damper gives
        # nothing: a push is not applied and nothing moves.
        _, _, values = send_until(listener, publisher, 800.0, lambda level, message, v: int(
            v['strut_force_command accepted']) >= 50)
        assert float(values['strut_force_command [N]']) == 800.0
        assert float(values['applied strut force [N]']) == 0.0
        heave = floats(listener, 'body_heave')
        assert len(heave) > 50 and np.max(np.abs(heave - rest.body_heave)) < 1e-12
        assert set_parameters(listener, NODE, {'ride.semi_active': False})[0].successful
        # Clamped to ride.max_force, counted.
        _, _, values = send_until(listener, publisher, 5000.0, lambda level, message, v: int(
            v['strut_force_command clamped']) >= 10)
        assert float(values['applied strut force [N]']) == 1000.0
        assert float(values['strut_force_command [N]']) == 1000.0
        # Non-finite commands: refused, counted, nothing of them applied (the last good
        # command stays, with its age, and times out).
        # Each sent until the node has refused more (depth 1, best effort: a loaded host
        # may lose some on the way).
        refused = 0
        for value in (math.nan, math.inf, -math.inf):
            _, _, values = send_until(listener, publisher, value, lambda level, message, v, r=(
                refused): int(v['strut_force_command refused']) >= r + 5)
            refused = int(values['strut_force_command refused'])
        assert float(values['strut_force_command [N]']) == 1000.0
        assert float(values['applied strut force [N]']) == 0.0
        listener.clear()
        time.sleep(0.3)
        assert np.all(np.isfinite(floats(listener, 'strut_force')))
        assert not set_parameters(listener, NODE, {'road.profile': 'sine'})[0].successful
        assert node.stop()[0] == 0


def test_runtime_changes_and_read_only_parameters(domain):
    sine = {'road.profile': 'sine', 'road.amplitude': 0.01, 'road.frequency': 2.0}
    with Listener(domain) as listener, road_node(domain, managed=False, **sine) as node:
        subscribe(listener)
        assert listener.wait_for_messages('/joint_states', 200)
        results = set_parameters(listener, NODE, {'quarter_car.sprung_mass': 300.0})
        assert not results[0].successful
        assert results[0].reason.startswith('quarter_car.sprung_mass = 300.0: read-only in '
                                            'drive.mode road')
        assert not set_parameters(listener, NODE, {'hardpoints.strut_top': [0.53, 0.83]})[
            0].successful
        listener.clear()
        time.sleep(0.3)
        before_ns = time.time_ns()  # the node stamps on the same (system) clock
        for result in set_parameters(listener, NODE, {'damper.bump': 500.0,
                                                      'spring.rate': 25000.0}):
            assert result.successful, result.reason
        after_ns = time.time_ns()
        time.sleep(0.5)
        messages = listener.received('/joint_states')
        # The road's amplitude: it applies from the next step (the road height jumps).
        assert set_parameters(listener, NODE, {'road.amplitude': 0.03})[0].successful
        changed_ns = time.time_ns()
        time.sleep(1.5)
        wider = [m for m in listener.received('/joint_states')
                 if stamp_ns(m) > changed_ns + 500_000_000]
        assert node.stop()[0] == 0
    stamps = np.array([stamp_ns(m) for m in messages])
    assert stamps[0] < before_ns and stamps[-1] > after_ns
    # No jump: between any two samples the strut moved as its velocities say (trapezoid,
    # error below 5 m/s^2 dt^2; a jump of the state is centimetres).
    for earlier, later in zip(messages, messages[1:]):
        dt = (stamp_ns(later) - stamp_ns(earlier)) * 1e-9
        travel = later.position[2] - earlier.position[2]
        mean = 0.5 * (later.velocity[2] + earlier.velocity[2])
        assert abs(travel - mean * dt) < 5.0 * dt * dt + 1e-9, (dt, travel, mean)
    # And the new road applies: the strut swings wider.
    swing = [m.position[2] for m in wider]
    early = [m.position[2] for m in messages]
    assert len(swing) > 50
    assert max(swing) - min(swing) > 1.5 * (max(early) - min(early))


@pytest.mark.parametrize('parameters, fragment', [
    ({'ride.step': 0.02}, 'ride.step = 0.02 s: must be <= 1 / publish_rate'),
    ({'road.profile': 'cobbles'}, "road.profile = 'cobbles': must be one of"),
    ({'ride.max_force': -1.0}, 'ride.max_force = -1.0'),
    ({'spring.rate': 0.0}, 'spring.rate = 0.0 N/m: must be > 0.0'),
])
def test_bad_road_parameters_end_the_start_with_one_line(domain, parameters, fragment):
    result = run_node_to_exit(
        domain, params_file=QUARTER_CAR, executable=corner_node(domain).args[:1],
        parameters={'drive.mode': 'road', 'publish_rate': 100.0, **parameters})
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() + result.stdout.splitlines()
             if fragment in line]
    assert len(lines) == 1, result.stderr + result.stdout


def skyhook_executable():
    found = shutil.which('iscm-skyhook') or shutil.which(
        'iscm-skyhook', path=os.path.dirname(sys.executable))
    assert found, 'iscm-skyhook is not installed'
    return [found]


def test_skyhook_parameters_follow_the_nodes_rules(domain):
    """The nodes' rules: executor read-only, gain in its range; a refused set says why."""
    with Listener(domain) as listener, NodeProcess(
            domain, params_file=None, executable=skyhook_executable(),
            parameters={'gain': 1500.0}) as controller:
        assert listener.wait_for(
            lambda: listener.node.count_publishers('/strut_force_command') >= 1)
        (result,) = set_parameters(listener, '/iscm_skyhook', {'executor': 'events'})
        assert not result.successful and 'read-only' in result.reason, result.reason
        (result,) = set_parameters(listener, '/iscm_skyhook', {'gain': -1.0})
        assert not result.successful and 'gain' in result.reason, result.reason
        (result,) = set_parameters(listener, '/iscm_skyhook', {'gain': 2500.0})
        assert result.successful, result.reason
        assert get_parameters(listener, '/iscm_skyhook', ['gain', 'executor']) == {
            'gain': 2500.0, 'executor': 'auto'}
        assert controller.stop()[0] == 0


def body_acceleration_rms(domain, gain):
    """Run the soft-damped plant on the ISO road; body acceleration RMS over t = 1 ... 6 s."""
    with contextlib.ExitStack() as stack:
        listener = stack.enter_context(Listener(domain))
        node = stack.enter_context(road_node(domain, **SOFT, **ISO))
        subscribe(listener)
        controller = None
        if gain:  # (the stack stops it, whatever happens)
            controller = stack.enter_context(NodeProcess(
                domain, params_file=None, executable=skyhook_executable(),
                parameters={'gain': gain}))
            assert listener.wait_for(
                lambda: listener.node.count_publishers('/strut_force_command') >= 1)
        activate(listener)

        def span():
            messages = listener.received('/joint_states')
            return (stamp_ns(messages[-1]) - stamp_ns(messages[0])) * 1e-9 if messages else 0.0

        assert listener.wait_for(lambda: span() > 6.0, 120.0)
        time.sleep(0.2)
        messages = listener.received('/joint_states')
        acceleration = floats(listener, 'body_acceleration')
        # Sample i is JointState i (the same ticks, reliable, all from t = 0): plant time
        # 1 s ... 6 s by the stamps.
        times = (np.array([stamp_ns(m) for m in messages]) - stamp_ns(messages[0])) * 1e-9
        count = min(len(times), len(acceleration))
        window = (times[:count] >= 1.0) & (times[:count] <= 6.0)
        acceleration = acceleration[:count][window]
        assert acceleration.size > 200
        _, _, values = status_values(listener) or wait_status(listener, lambda *s: True)
        if controller is not None:
            assert controller.stop()[0] == 0
        assert node.stop()[0] == 0
    return float(np.sqrt(np.mean(acceleration ** 2))), values


def test_the_skyhook_loop_lowers_body_acceleration(domain):
    passive, _ = body_acceleration_rms(domain, 0.0)
    skyhook, values = body_acceleration_rms(domain, 4000.0)
    assert int(values['strut_force_command accepted']) > 300  # a loop, closed over DDS
    # Library prediction for this road and window (1 step of delay): 1.10 -> 0.89 m/s^2.
    assert skyhook < 0.9 * passive, (passive, skyhook)


def test_the_road_from_a_topic_is_held_and_bad_heights_refused(domain):
    model, _ = model_of()
    with Listener(domain) as listener, road_node(
            domain, managed=False, **{'road.profile': 'topic', 'damper.bump': 8000.0,
                                      'damper.rebound': 8000.0}) as node:
        subscribe(listener)
        publisher = command_publisher(listener, '/road_height_command')
        # (Depth 1: one height at a time, each until the node's diagnostics count it.)
        send_until(listener, publisher, 0.02, lambda level, message, v: int(
            v['road_height_command accepted']) >= 1)
        for count, value in enumerate((math.nan, math.inf, 1.5), start=1):
            _, _, values = send_until(listener, publisher, value, lambda l_, m_, v: int(
                v['road_height_command refused']) >= count)
        assert values['road_height_command [m]'] == '0.02'
        time.sleep(6.0)  # held: the car settles on it
        listener.clear()
        time.sleep(0.3)
        road, heave = floats(listener, 'road_height'), floats(listener, 'body_heave')
        assert node.stop()[0] == 0
    assert np.all(road == 0.02)
    assert np.max(np.abs(heave - static_equilibrium(model, 0.02).body_heave)) < 2e-5


def test_leaving_the_travel_range_holds_the_last_state_with_an_error(domain):
    high_bump = dict(BUMP, **{'road.height': 0.3, 'road.start': 0.5})
    with Listener(domain) as listener, road_node(domain, managed=False, **high_bump) as node:
        subscribe(listener)
        level, message, values = wait_status(
            listener, lambda level, message, v: 'ride plant stopped' in message, 15.0)
        assert level == DiagnosticStatus.ERROR
        assert 'travel.bump = 0.08 m' in message and 'holding the last valid state' in message
        listener.clear()
        time.sleep(1.5)
        assert listener.received('/joint_states') == []  # nothing invalid, nothing new
        assert node.process.poll() is None  # still up, still answering
        assert status_values(listener)[0] == DiagnosticStatus.ERROR
        assert node.stop()[0] == 0


def test_with_sim_time_the_plant_follows_clock(domain):
    from rosgraph_msgs.msg import Clock
    model, ride = model_of(**BUMP)
    history = simulate(model, build_road(ride.road), 1.0, 1.0 / STEP,
                       integrator=RideIntegrator(model, **TIGHT))
    start_ns = 1000 * 1_000_000_000
    with Listener(domain) as listener, road_node(domain, managed=False, use_sim_time=True,
                                                 **BUMP) as node:
        subscribe(listener)
        clock = listener.node.create_publisher(Clock, '/clock', 10)
        assert listener.wait_for(lambda: clock.get_subscription_count() > 0)
        # Sim time at half speed, in 1 ms ticks: 1000 s ... 1001 s.
        for k in range(1001):
            message = Clock()
            message.clock.sec, message.clock.nanosec = divmod(start_ns + k * STEP_NS,
                                                              1_000_000_000)
            clock.publish(message)
            time.sleep(0.002)
        time.sleep(0.5)
        messages = listener.received('/joint_states')
        assert node.stop()[0] == 0
    assert len(messages) > 50
    stamps = np.array([stamp_ns(m) for m in messages])
    assert np.all((stamps >= start_ns) & (stamps <= start_ns + 1001 * STEP_NS))
    # The plant's t = 0 is the first /clock it ticked on: the stamps are on that grid,
    # and the states are the library's at t = stamp - that first tick.
    first = min(stamps)
    indices = (stamps - first) // STEP_NS
    assert np.all((stamps - first) % STEP_NS == 0)
    offset = next(k for k in range(0, 200) if np.max(np.abs(
        np.array([m.position[2] for m in messages])
        - history.strut_length[np.minimum(indices + k, history.time.size - 1)])) < 1e-6)
    assert offset < 200 and indices[-1] + offset > 400  # well past the bump (t = 0.3 s)

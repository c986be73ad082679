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
Real-DDS test harness: iscm_node in its own process, listeners in this one.

Each :class:`NodeProcess` runs the installed ``iscm_node`` executable the way
a user does (``--ros-args --params-file ...``) on a random ``ROS_DOMAIN_ID``
with localhost-only discovery; a :class:`Listener` joins the same domain from
the test process through its own rclpy context.
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from typing import Any, Callable, Optional

from helpers import random_domain_id  # noqa: F401 - tests import it here
from iscm_ros.kinematics import Geometry, solve_state
from iscm_ros.tools.ros_env import find_node_executable, isolated_environment
from pytest import approx
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

#: The repository root (this file is test/support/ros_harness.py).
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, 'config', 'iscm.yaml')


def node_executable() -> list[str]:
    """Return the installed ``iscm_node`` (ISCM_NODE_EXECUTABLE overrides the PATH look-up)."""
    found = find_node_executable()
    if found is None:
        raise RuntimeError('iscm_node is not installed: run scripts/setup_venv.sh first')
    return [found]


#: The process environment for one isolated test domain.
ros_environment = isolated_environment


class NodeProcess:
    """``iscm_node`` started in its own process; a context manager."""

    def __init__(self, domain_id: int, params_file: Optional[str] = CONFIG,
                 namespace: Optional[str] = None, parameters: Optional[dict] = None,
                 remaps: Optional[dict] = None, extra_args: Optional[list[str]] = None,
                 executable: Optional[list[str]] = None) -> None:
        args = list(executable or node_executable()) + ['--ros-args']
        if params_file is not None:
            args += ['--params-file', params_file]
        if namespace:
            args += ['-r', f'__ns:={namespace}']
        for name, value in (remaps or {}).items():
            args += ['-r', f'{name}:={value}']
        for name, value in (parameters or {}).items():
            args += ['-p', f'{name}:={_ros_arg_value(value)}']
        args += extra_args or []
        self.args = args
        self.env = ros_environment(domain_id)
        self.process: Optional[subprocess.Popen] = None
        self.stdout = ''
        self.stderr = ''

    def __enter__(self) -> 'NodeProcess':
        self.process = subprocess.Popen(self.args, env=self.env, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.process is not None and self.process.poll() is None:
            self.stop()

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> tuple[int, float]:
        """Send ``sig``, wait; returns (exit status, seconds it took to exit)."""
        assert self.process is not None
        start = time.monotonic()
        self.process.send_signal(sig)
        try:
            self.stdout, self.stderr = self.process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.stdout, self.stderr = self.process.communicate()
            raise
        return self.process.returncode, time.monotonic() - start

    def wait(self, timeout: float = 20.0) -> int:
        """Wait for the process to exit by itself; returns its status."""
        assert self.process is not None
        self.stdout, self.stderr = self.process.communicate(timeout=timeout)
        return self.process.returncode


def run_node_to_exit(domain_id: int, timeout: float = 20.0, **kwargs: Any
                     ) -> subprocess.CompletedProcess:
    """Run iscm_node expecting it to exit by itself (bad input)."""
    node = NodeProcess(domain_id, **kwargs)
    return subprocess.run(node.args, env=node.env, capture_output=True, text=True,
                          timeout=timeout)


def _ros_arg_value(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_ros_arg_value(v) for v in value) + ']'
    return str(value) if not isinstance(value, float) else repr(value)


class Listener:
    """An rclpy node on the test's domain, spun in a background thread."""

    def __init__(self, domain_id: int, name: str = 'iscm_test_listener') -> None:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.messages: dict[str, list[tuple[float, Any]]] = {}
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def subscribe(self, topic: str, message_type: Any, depth: int = 1000,
                  qos: Optional[QoSProfile] = None) -> Any:
        """
        Record every message on ``topic`` with its receive time (time.time()).

        Returns the subscription (its ``get_publisher_count()`` tells when it matched).
        """
        self.messages.setdefault(topic, [])

        def record(message: Any, topic: str = topic) -> None:
            with self.lock:
                self.messages[topic].append((time.time(), message))

        profile = qos or QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        return self.node.create_subscription(message_type, topic, record, profile)

    def received(self, topic: str) -> list[Any]:
        """Return the messages received on ``topic`` so far."""
        with self.lock:
            return [message for _, message in self.messages.get(topic, [])]

    def wait_for(self, condition: Callable[[], bool], timeout: float = 30.0) -> bool:
        """Poll ``condition`` until true or ``timeout`` seconds pass."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            time.sleep(0.02)
        return condition()

    def wait_for_messages(self, topic: str, count: int, timeout: float = 30.0) -> list[Any]:
        """Wait until ``count`` messages arrived on ``topic``; return them."""
        self.wait_for(lambda: len(self.received(topic)) >= count, timeout)
        return self.received(topic)

    def clear(self) -> None:
        """Forget the messages received so far."""
        with self.lock:
            for messages in self.messages.values():
                messages.clear()

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> 'Listener':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def stamp_seconds(message: Any) -> float:
    """header.stamp of ``message`` in seconds."""
    return message.header.stamp.sec + message.header.stamp.nanosec * 1e-9


def stamp_ns(message: Any) -> int:
    """header.stamp of ``message`` in integer nanoseconds."""
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


def set_parameters(listener: Listener, node_name: str, values: dict[str, Any],
                   atomically: bool = False, timeout: float = 10.0) -> list[Any]:
    """Call ``<node_name>/set_parameters[_atomically]``; returns the SetParametersResults."""
    from rcl_interfaces.srv import SetParameters, SetParametersAtomically
    from rclpy.parameter import Parameter

    service_type = SetParametersAtomically if atomically else SetParameters
    suffix = 'set_parameters_atomically' if atomically else 'set_parameters'
    client = listener.node.create_client(service_type, f'{node_name}/{suffix}')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f'{node_name}/{suffix} not available')
        request = service_type.Request()
        request.parameters = [Parameter(name, value=value).to_parameter_msg()
                              for name, value in values.items()]
        future = client.call_async(request)
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        if not future.done():
            raise TimeoutError(f'{node_name}/{suffix} did not answer')
        response = future.result()
        return [response.result] if atomically else list(response.results)
    finally:
        listener.node.destroy_client(client)


def assert_matches_kinematics(joint_states: list, geometry: Geometry = Geometry(),
                              tolerance: float = 1e-12) -> None:
    """Assert every JointState equals the closed form at its own crank angle."""
    for message in joint_states:
        crank_angle, slider_angle, coupler_length = message.position
        crank_velocity = message.velocity[0]
        expected = solve_state(geometry, crank_angle, crank_velocity, 0.0)
        assert slider_angle == approx(expected.slider_angle, abs=tolerance)
        assert coupler_length == approx(expected.coupler_length, abs=tolerance)
        assert message.velocity[1] == approx(expected.slider_angular_velocity,
                                             rel=1e-9, abs=1e-12)
        assert message.velocity[2] == approx(expected.coupler_velocity, rel=1e-9, abs=1e-12)


def matches_kinematics(message: Any, geometry: Geometry, tolerance: float = 1e-12) -> bool:
    """Return whether one JointState is the closed form of ``geometry`` at its crank angle."""
    crank_angle, slider_angle, coupler_length = message.position
    expected = solve_state(geometry, crank_angle, message.velocity[0], 0.0)
    return (slider_angle == approx(expected.slider_angle, abs=tolerance)
            and coupler_length == approx(expected.coupler_length, abs=tolerance)
            and message.velocity[1] == approx(expected.slider_angular_velocity,
                                              rel=1e-9, abs=1e-12)
            and message.velocity[2] == approx(expected.coupler_velocity, rel=1e-9, abs=1e-12))


def get_parameters(listener: Listener, node_name: str, names: list[str],
                   timeout: float = 10.0) -> dict[str, Any]:
    """Call ``<node_name>/get_parameters``; returns {name: Python value} (None if unset)."""
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python

    client = listener.node.create_client(GetParameters, f'{node_name}/get_parameters')
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f'{node_name}/get_parameters not available')
        future = client.call_async(GetParameters.Request(names=list(names)))
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        if not future.done():
            raise TimeoutError(f'{node_name}/get_parameters did not answer')
        values = future.result().values
        return {name: parameter_value_to_python(value) for name, value in zip(names, values)}
    finally:
        listener.node.destroy_client(client)

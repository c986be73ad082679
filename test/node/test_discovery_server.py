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
iscm_node and a subscriber that find each other only through a Fast DDS discovery server.

The test starts ``fast-discovery-server`` (shipped with the Fast DDS wheel) on loopback and
gives both sides ``ROS_DISCOVERY_SERVER`` with ``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT``
(the middleware's own configuration: a discovery-server client, no multicast discovery).
Controls show that the node is reachable through the server and through nothing else.
Every subscriber runs in a process of its own: Fast DDS reads its discovery configuration
once per process, so an in-process client would leave the test process a client of a
server that no longer runs.
"""

import os
import shutil
import socket
import subprocess
import sys
import time

import pytest
from ros_harness import NodeProcess, random_domain_id, ros_environment

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SERVER = 'fast-discovery-server'
#: argv: topic, count, timeout [s]; prints how many JointStates arrived.
SUBSCRIBER = """
import sys, time
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
topic, count, timeout = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
rclpy.init()
node = rclpy.create_node('discovery_test_subscriber')
received = []
node.create_subscription(JointState, topic, received.append, 10)
executor = SingleThreadedExecutor()
executor.add_node(node)
deadline = time.monotonic() + timeout
while len(received) < count and time.monotonic() < deadline:
    executor.spin_once(timeout_sec=0.05)
print(len(received))
"""


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


class DiscoveryServer:
    """``fast-discovery-server -i 0`` listening on 127.0.0.1:``port``; a context manager."""

    def __init__(self, port: int) -> None:
        executable = shutil.which(SERVER)
        assert executable, f'{SERVER} is not on PATH (it comes with the Fast DDS wheel)'
        self.args = [executable, '-i', '0', '-l', '127.0.0.1', '-p', str(port)]
        self.process = None
        self.output = ''

    def __enter__(self) -> 'DiscoveryServer':
        # The test process runs with the ROS wheels' LD_LIBRARY_PATH, which the server needs.
        self.process = subprocess.Popen(self.args, stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True)
        deadline = time.monotonic() + 10.0
        lines = []
        while time.monotonic() < deadline:
            line = self.process.stdout.readline()
            lines.append(line)
            if 'Server is running' in line or not line:
                break
        self.output = ''.join(lines)
        assert 'Server is running' in self.output, self.output
        return self

    def __exit__(self, *exc) -> None:
        self.process.terminate()
        rest, _ = self.process.communicate(timeout=10.0)
        self.output += rest


def _client_environment(port: int) -> dict[str, str]:
    return {'ROS_DISCOVERY_SERVER': f'127.0.0.1:{port}',
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT'}


def _node(domain: int, port: int, namespace: str) -> NodeProcess:
    node = NodeProcess(domain, namespace=namespace)
    node.env.update(_client_environment(port))
    return node


def _received(domain: int, topic: str, count: int, timeout: float,
              discovery: dict[str, str]) -> int:
    """Run a subscriber in its own process with ``discovery``; return what it received."""
    env = ros_environment(domain)
    env.pop('ROS_DISCOVERY_SERVER', None)
    env.update(discovery)
    result = subprocess.run([sys.executable, '-c', SUBSCRIBER, topic, str(count), str(timeout)],
                            env=env, capture_output=True, text=True, timeout=timeout + 60.0)
    assert result.returncode == 0, result.stderr
    return int(result.stdout.split()[-1])


def test_node_and_subscriber_discover_each_other_through_the_server_only():
    domain, port = random_domain_id(), _free_udp_port()
    namespace = f'/ds_{os.getpid()}'
    topic = f'{namespace}/joint_states'
    with DiscoveryServer(port), _node(domain, port, namespace) as node:
        # Control: a subscriber with the middleware's multicast discovery and no server, on
        # the same domain, does not see the node, so what arrives below comes through the
        # server.  (A LOCALHOST-range
        # subscriber would: its static peer 127.0.0.1 reaches the client's unicast
        # locators; see docs/deployment.md, "Discovery server".)
        via_multicast = _received(domain, topic, 1, 3.0,
                                  {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT'})
        via_server = _received(domain, topic, 50, 30.0, _client_environment(port))
        assert node.stop()[0] == 0, node.stderr
    assert via_server >= 50
    assert via_multicast == 0


def test_without_a_running_server_nothing_is_discovered():
    domain, port = random_domain_id(), _free_udp_port()
    namespace = f'/ds_off_{os.getpid()}'
    with _node(domain, port, namespace) as node:
        received = _received(domain, f'{namespace}/joint_states', 1, 4.0,
                             _client_environment(port))
        assert node.stop()[0] == 0, node.stderr
    assert received == 0

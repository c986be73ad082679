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
The public ROS contract of iscm_node: its name, topics, joint names, QoS, units, colours.

Plain constants, no rclpy: the node, the tools, the benchmark and the tests take
their names from here, so none of them imports the node (or rclpy) for a name.
All topic names are relative, so namespaces and remapping apply to them.
"""

import math

#: Node name (and the key of its section in a parameter file).
NODE_NAME = 'iscm_node'

#: sensor_msgs/JointState: position [theta2, theta4, L3], velocity [omega2, omega4, dL3/dt].
JOINT_STATES_TOPIC = 'joint_states'
#: std_msgs/Float64 topics, each carrying the MechanismState field of the same name (SI).
FLOAT_TOPICS = (
    'coupler_length', 'coupler_velocity', 'coupler_acceleration',
    'slider_angle', 'slider_angular_velocity', 'slider_angular_acceleration',
)
#: The seven state topics of one tick, JointState first.
STATE_TOPICS = (JOINT_STATES_TOPIC,) + FLOAT_TOPICS
#: visualization_msgs/MarkerArray, latched (transient local, depth 1).
MARKERS_TOPIC = 'mechanism_markers'
#: diagnostic_msgs/DiagnosticArray, absolute as the ROS convention wants.
DIAGNOSTICS_TOPIC = '/diagnostics'
#: sensor_msgs/JointState input of ``drive.mode: joint_state`` (relative: namespaces and
#: remapping apply), both nodes.
DRIVE_TOPIC = 'drive_joint_states'
#: History depth of its subscription: under a flood the newest sample wins.
DRIVE_QOS_DEPTH = 1

#: Default JointState names: crank (theta2, revolute), slider (theta4, revolute),
#: coupler (L3, prismatic).
DEFAULT_JOINT_NAMES = ('crank_joint', 'slider_joint', 'coupler_joint')
#: Index of each joint in iscm_node's ``joint_names`` and JointState arrays.
CRANK_INDEX, SLIDER_INDEX, COUPLER_INDEX = range(3)
#: Roles a followed ``drive.joint`` of iscm_node takes, each with its joint's index: the
#: crank (its position is theta2: forward solve) or the coupler (L3: inverse solve).
CRANK_ROLE, COUPLER_ROLE = 'crank', 'coupler'
JOINT_ROLES = {CRANK_ROLE: CRANK_INDEX, COUPLER_ROLE: COUPLER_INDEX}

#: Node name of the MacPherson corner (and the key of its section in a parameter file).
MACPHERSON_NODE_NAME = 'macpherson_node'
#: Its std_msgs/Float64 topics, each carrying the corner output of the same name (SI).
MACPHERSON_FLOAT_TOPICS = (
    'wheel_travel', 'strut_length', 'strut_velocity', 'motion_ratio', 'camber_angle',
    'camber_gain', 'half_track', 'roll_center_height', 'kingpin_inclination', 'scrub_radius',
)
#: Its default JointState names: lower arm (revolute at lower_arm_inboard), strut top
#: (revolute at strut_top), strut (prismatic, strut_top -> strut_bottom).
MACPHERSON_JOINT_NAMES = ('lower_arm_joint', 'strut_top_joint', 'strut_joint')
#: Index of each joint in macpherson_node's ``joint_names`` and JointState arrays.
LOWER_ARM_INDEX, STRUT_TOP_INDEX, STRUT_INDEX = range(3)
#: Roles a followed ``drive.joint`` of macpherson_node takes, each with its joint's index:
#: the lower arm (a ride-height sensor: forward solve) or the strut (a damper
#: potentiometer: closed-form inverse).
LOWER_ARM_ROLE, STRUT_ROLE = 'lower_arm', 'strut'
CORNER_JOINT_ROLES = {LOWER_ARM_ROLE: LOWER_ARM_INDEX, STRUT_ROLE: STRUT_INDEX}
#: drive.mode road: the ride plant's extra Float64 outputs and its two inputs (Float64).
MACPHERSON_RIDE_TOPICS = ('body_heave', 'body_velocity', 'body_acceleration', 'tyre_force',
                          'strut_force', 'road_height')
STRUT_FORCE_COMMAND_TOPIC = 'strut_force_command'
ROAD_HEIGHT_COMMAND_TOPIC = 'road_height_command'

#: MechanismState fields of JointState position and velocity, in joint order.
JOINT_POSITION_FIELDS = ('crank_angle', 'slider_angle', 'coupler_length')
JOINT_VELOCITY_FIELDS = ('crank_velocity', 'slider_angular_velocity', 'coupler_velocity')

#: History depth of the state topics (reliable, volatile, keep last).
STATE_QOS_DEPTH = 10
#: History depth of the diagnostics topic.
DIAGNOSTICS_QOS_DEPTH = 10

#: The rclpy executors a node runs: rclpy's EventsExecutor, its SingleThreadedExecutor.
EVENTS_EXECUTOR, SINGLE_THREADED_EXECUTOR = 'events', 'single_threaded'
EXECUTORS = (EVENTS_EXECUTOR, SINGLE_THREADED_EXECUTOR)
#: The ``executor`` value that picks one of EXECUTORS when the node is made (the default).
AUTO_EXECUTOR = 'auto'
#: Values of the ``executor`` parameter.
EXECUTOR_CHOICES = (AUTO_EXECUTOR,) + EXECUTORS
#: Highest ``publish_rate`` (and ``marker_rate``) the node accepts [Hz].
MAX_PUBLISH_RATE = 10000.0

#: Unit of each state field: (SI unit, a human unit, the factor from SI to it).
UNITS = {
    'crank_angle': ('rad', 'deg', 180.0 / math.pi),
    'crank_velocity': ('rad/s', 'rpm', 30.0 / math.pi),
    'crank_acceleration': ('rad/s^2', 'deg/s^2', 180.0 / math.pi),
    'slider_angle': ('rad', 'deg', 180.0 / math.pi),
    'slider_angular_velocity': ('rad/s', 'deg/s', 180.0 / math.pi),
    'slider_angular_acceleration': ('rad/s^2', 'deg/s^2', 180.0 / math.pi),
    'coupler_length': ('m', 'mm', 1e3),
    'coupler_velocity': ('m/s', 'mm/s', 1e3),
    'coupler_acceleration': ('m/s^2', 'mm/s^2', 1e3),
}

#: RGBA of the parts, the same in the markers and the URDF materials.
COLOURS = {
    'ground': (0.55, 0.55, 0.55, 1.0),
    'pin': (0.15, 0.15, 0.15, 1.0),
    'crank': (0.20, 0.45, 0.90, 1.0),
    'slider': (0.20, 0.70, 0.30, 1.0),
    'coupler': (0.95, 0.55, 0.10, 1.0),
    'joint': (0.85, 0.10, 0.10, 1.0),
    'label': (1.0, 1.0, 1.0, 1.0),
}
#: RGBA of the MacPherson corner's parts, the same in macpherson_node's markers and in
#: macpherson-urdf's materials (named ``macpherson_<part>`` there).
MACPHERSON_COLOURS = {
    'body': (0.15, 0.15, 0.15, 1.0),
    'reference': (0.55, 0.55, 0.55, 0.6),
    'arm': (0.20, 0.45, 0.90, 1.0),
    'rod': (0.75, 0.75, 0.80, 1.0),
    'damper': (0.20, 0.70, 0.30, 1.0),
    'knuckle': (0.95, 0.55, 0.10, 1.0),
    'wheel': (0.10, 0.10, 0.10, 0.5),
    'construction': (0.85, 0.10, 0.10, 0.8),
    'roll_center': (0.60, 0.10, 0.80, 0.9),
}
#: Tyre width as a fraction of the wheel radius (front view), in the markers and the URDF.
TYRE_WIDTH_FRACTION = 0.65

"""
The public ROS contract of iscm_node: its name, topics, joint names and QoS.

Plain constants, no rclpy: the node, the tools, the benchmark and the tests take
their names from here, so none of them imports the node (or rclpy) for a name.
All topic names are relative, so namespaces and remapping apply to them.
"""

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

#: Default JointState names: crank (theta2, revolute), slider (theta4, revolute),
#: coupler (L3, prismatic).
DEFAULT_JOINT_NAMES = ('crank_joint', 'slider_joint', 'coupler_joint')

#: History depth of the state topics (reliable, volatile, keep last).
STATE_QOS_DEPTH = 10
#: History depth of the diagnostics topic.
DIAGNOSTICS_QOS_DEPTH = 10

#: Values of the ``executor`` parameter.
EXECUTORS = ('events', 'single_threaded')
#: Highest ``publish_rate`` (and ``marker_rate``) the node accepts [Hz].
MAX_PUBLISH_RATE = 10000.0

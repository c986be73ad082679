"""iscm_ros: ISCM maths (kinematics/, parameters/), its ROS 2 shell (node/) and tools (tools/)."""

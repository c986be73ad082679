# Parameters of iscm_node (SI units, REP 103).  The '/**' key applies this
# section to iscm_node in any namespace; a plain 'iscm_node:' key would only
# match a node in the root namespace.
/**:
  ros__parameters:
    # L1, distance O->C between crank pivot and slider pivot [m]
    ground_length: 0.030
    # L2, crank O->A [m]
    crank_length: 0.010
    # L4, slider arm C->B: offset of the coupler line from C [m].
    # Must satisfy slider_offset < |ground_length - crank_length|.
    slider_offset: 0.005
    # 'positive' (the paper's root of Eq. 12) or 'negative' (mirrored) [read-only]
    assembly_branch: positive
    # theta2 at start [rad] [read-only]
    initial_crank_angle: 0.0
    # omega2, crank angular velocity at start [rad/s]
    crank_velocity: 15.0
    # alpha2, constant crank angular acceleration [rad/s^2]
    crank_acceleration: 0.0
    # timer rate of computation and publication [Hz], (0, 10000]
    publish_rate: 100.0
    # JointState names: crank (theta2), slider (theta4), coupler (L3) [read-only]
    joint_names: [crank_joint, slider_joint, coupler_joint]
    # frame of the RViz markers, O at its origin [read-only]
    frame_id: base_link
    # rate of mechanism_markers [Hz] (every N-th tick,
    # N = max(1, round(publish_rate / marker_rate))); 0 disables them
    marker_rate: 10.0
    # rclpy executor: 'auto' (single_threaded when the node subscribes to an input topic
    # in its drive.mode or to /clock with use_sim_time, else events), 'events' or
    # 'single_threaded' [read-only]
    executor: auto

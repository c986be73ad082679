# The front axle: a left and a right MacPherson corner, one macpherson_node in each of the
# namespaces front_left and front_right (launch/front_axle.launch.py).  The right corner
# is the left one mirrored in the centreline (every y negated), so both report the same
# kinematics; '/**' holds what they share.  ISO 8855 front view, [y, z] in metres.
# Managed corners: launch with managed:=true (and autostart:=false for a lifecycle manager).
/**:
  ros__parameters:
    travel:
      bump: 0.08
      rebound: 0.08
    drive:
      offset: 0.0
      amplitude: 0.05
      frequency: 1.5
    publish_rate: 100.0
    marker_rate: 10.0
/front_left/macpherson_node:
  ros__parameters:
    hardpoints:
      lower_arm_inboard: [0.230, 0.200]
      lower_ball_joint: [0.675, 0.165]
      strut_top: [0.530, 0.820]
      strut_bottom: [0.596, 0.405]
      wheel_center: [0.7413, 0.300]
      contact_patch: [0.745, 0.0]
/front_right/macpherson_node:
  ros__parameters:
    hardpoints:
      lower_arm_inboard: [-0.230, 0.200]
      lower_ball_joint: [-0.675, 0.165]
      strut_top: [-0.530, 0.820]
      strut_bottom: [-0.596, 0.405]
      wheel_center: [-0.7413, 0.300]
      contact_patch: [-0.745, 0.0]

# Four MacPherson-like corners of a car, one iscm_node per namespace.
# Each section applies to the node of one namespace only; '/**' sets the
# parameters they share.  SI units: metres, radians, seconds.
/**:
  ros__parameters:
    publish_rate: 100.0
    crank_velocity: 15.0
/front_left/iscm_node:
  ros__parameters:
    ground_length: 0.030
    crank_length: 0.010
    slider_offset: 0.005
/front_right/iscm_node:
  ros__parameters:
    ground_length: 0.030
    crank_length: 0.010
    slider_offset: 0.005
    assembly_branch: negative   # mirrored side of the car
/rear_left/iscm_node:
  ros__parameters:
    ground_length: 0.036
    crank_length: 0.012
    slider_offset: 0.006
    initial_crank_angle: 1.5707963267948966
/rear_right/iscm_node:
  ros__parameters:
    ground_length: 0.036
    crank_length: 0.012
    slider_offset: 0.006
    assembly_branch: negative
    initial_crank_angle: 1.5707963267948966

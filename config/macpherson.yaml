# One MacPherson front corner of a compact car (left, y > 0), for macpherson_node and
# iscm-suspension.  ISO 8855 front view: y to the left, z up, origin on the ground under
# the vehicle centreline; [y, z] in metres at design.  A right corner is the same file
# with every y negated.  Definitions: docs/suspension.md.
/**:
  ros__parameters:
    hardpoints:
      lower_arm_inboard: [0.230, 0.200]   # O: lower arm body pivot
      lower_ball_joint: [0.675, 0.165]    # A: lower ball joint (arm 0.446 m)
      strut_top: [0.530, 0.820]           # C: top-mount pivot, 0.655 m above A
      strut_bottom: [0.596, 0.405]        # a knuckle point on the strut axis
      wheel_center: [0.7413, 0.300]       # wheel plane wheel_center -> contact_patch
      contact_patch: [0.745, 0.0]
    travel:
      bump: 0.08                          # wheel travel limits from design [m]
      rebound: 0.08
    drive:                                # shaker rig of macpherson_node:
      offset: 0.0                         # wheel_travel = offset
      amplitude: 0.05                     #   + amplitude * sin(2 pi frequency t) [m]
      frequency: 1.5                      # [Hz]
      # mode: joint_state                 # instead: follow drive_joint_states, joint
      # joint: strut_joint                #   lower_arm_joint or strut_joint (docs/drives.md)
    publish_rate: 100.0                   # macpherson_node: ticks per second [Hz]
    marker_rate: 10.0                     # mechanism_markers [Hz], 0.0 = off
    frame_id: base_link                   # vehicle frame of the markers
    joint_names: [lower_arm_joint, strut_top_joint, strut_joint]
    # managed: true                       # lifecycle node: configure/activate to publish

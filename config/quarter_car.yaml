# A MacPherson quarter car (left front corner of a compact car) for iscm-ride: the
# corner of config/macpherson.yaml (hardpoints at rest on a flat road, z = 0 at the
# ground) with the ride sections.  Definitions and defaults: docs/ride.md.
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
    quarter_car:                          # masses and inertias (SI); docs/ride.md
      sprung_mass: 400.0                  # body share of this corner [kg]
      lower_arm_mass: 4.0                 # at mid lower_arm_inboard - lower_ball_joint [kg]
      lower_arm_inertia: 0.07             # about that centre [kg m^2]
      unsprung_mass: 40.0                 # knuckle, hub, wheel, tyre, strut tube [kg]
      unsprung_inertia: 1.0               # about wheel_center [kg m^2]
      gravity: 9.80665                    # [m/s^2]
    spring:
      rate: 30000.0                       # 30 N/mm along the strut [N/m]
      # free_length: 0.56                 # omitted: the design is the static equilibrium
    damper:
      bump: 1500.0                        # strut shortening [N s/m]
      rebound: 3000.0                     # strut extending [N s/m]
    tyre:
      rate: 250000.0                      # 250 N/mm vertical [N/m]
      damping: 0.0                        # [N s/m]
    road:
      profile: flat                       # flat, step, bump, sine, iso8608, csv

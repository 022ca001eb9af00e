# Franka Emika Panda with its hand: fixed base, mounted at the task's [x, y, z, yaw].
# Format: the README's "Robot file" section. Positions in rad (revolute) and m (prismatic).
name: panda
# Relative to example-robot-data's share/example-robot-data directory.
urdf: robots/panda_description/urdf/panda.urdf
srdf: robots/panda_description/srdf/panda.srdf
base:
  type: fixed
  footprint_radius: 0.15    # around panda_link0's origin [m]
tool_mount_frame: panda_hand
tool_mount:                 # default TCP pose in tool_mount_frame (a tool's `mount` overrides it)
  # panda_hand sits on the flange (panda_link8, turned -45 deg about z); its +z points out
  # of the flange along the last joint's axis, and the fingers close along its y axis.
  # The sponge is held between the fingertips (panda_hand_tcp is at z = 0.1034) with its
  # 0.07 m side across the fingers and 0.03 m of its 0.04 m body sticking out: the body
  # spans z = 0.095..0.135 and the TCP (centre of the contact face) is at z = 0.135.
  # Identity rotation: TCP +z is hand +z (out of the contact face), TCP +x hand +x,
  # TCP +y hand +y (the finger axis).
  xyz: [0.0, 0.0, 0.135]
  rpy: [0.0, 0.0, 0.0]
# Planned joints. The fingers (panda_finger_joint1, panda_finger_joint2) are locked at
# their home positions, closed on the 0.07 m wide sponge.
active_joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5,
                panda_joint6, panda_joint7]
home:        # franka's "ready" posture: hand pointing down in front of the base
  panda_joint1: 0.0
  panda_joint2: -0.785398
  panda_joint3: 0.0
  panda_joint4: -2.356194
  panda_joint5: 0.0
  panda_joint6: 1.570796
  panda_joint7: 0.785398
  panda_finger_joint1: 0.035
  panda_finger_joint2: 0.035
stowed:      # folded upright over the base, self-collision free (SRDF-filtered check). The
             # arm cannot fold inside the 0.15 m footprint (it reaches 0.21 m out here);
             # a fixed base has no base moves, so this is only a compact transit posture.
  panda_joint1: 0.0
  panda_joint2: -0.6
  panda_joint3: 0.0
  panda_joint4: -3.0
  panda_joint5: 0.0
  panda_joint6: 0.0
  panda_joint7: 0.785398
# Planning limits, applied in wipecli/robot/model.py: revolute joints
# min(URDF velocity, velocity_max); prismatic joints their URDF velocity. The base
# limits are unused for a fixed base but keep one file format.
limits:
  revolute: {velocity_max: 1.0, acceleration: 2.0}     # rad/s, rad/s^2
  prismatic: {acceleration: 0.1}                       # m/s^2
  base: {linear_velocity: 0.5, linear_acceleration: 1.0,   # m/s, m/s^2
         yaw_velocity: 1.0, yaw_acceleration: 2.0}         # rad/s, rad/s^2

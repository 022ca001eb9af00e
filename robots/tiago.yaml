# PAL TIAGo (PMB2 base, torso lift, 7-DOF arm, no hand): our stand-in for Rollin' Justin.
# Format: the README's "Robot file" section. Positions in rad (revolute) and m (prismatic).
name: tiago
# Relative to example-robot-data's share/example-robot-data directory. No SRDF ships
# with it: its never-colliding link pairs are sampled once and cached.
urdf: robots/tiago_description/robots/tiago_no_hand.urdf
srdf: null
base:
  type: planar              # base_x, base_y, base_yaw joints; differential drive
  footprint_radius: 0.27    # PMB2 base [m]
tool_mount_frame: arm_tool_link
tool_mount:                 # default TCP pose in tool_mount_frame (a tool's `mount` overrides it)
  # arm_tool_link is TIAGo's flange (end effectors attach there). Its +x axis points
  # out of the flange, along arm_7_link's +z (the last joint's axis), as FK shows; the
  # F/T sensor (wrist_ft_link, wrist_ft_tool_link) ends 0.021 m along that +x.
  # The sponge sits on a 0.03 m holder beyond the sensor: its 0.04 m body spans
  # x = 0.05..0.09 and the TCP (centre of the contact face) is at x = 0.09.
  # rpy (0, pi/2, 0) turns TCP +z onto flange +x (out of the contact face) and TCP +x
  # onto flange -z; TCP +y is flange +y.
  xyz: [0.09, 0.0, 0.0]
  rpy: [0.0, 1.5707963267948966, 0.0]
# Planned joints, after the base. Head (head_1_joint, head_2_joint) and wheels
# (wheel_left_joint, wheel_right_joint) are locked at their home positions.
active_joints: [torso_lift_joint, arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint,
                arm_5_joint, arm_6_joint, arm_7_joint]
home:        # arm in front of the robot: TCP pointing down at (0.55, -0.05, 0.88) m
  torso_lift_joint: 0.25
  arm_1_joint: 0.70
  arm_2_joint: 0.75
  arm_3_joint: -1.23
  arm_4_joint: 2.00
  arm_5_joint: 0.64
  arm_6_joint: -1.04
  arm_7_joint: 0.57
  head_1_joint: 0.0
  head_2_joint: -0.6          # looking down at the work surface
  wheel_left_joint: 0.0
  wheel_right_joint: 0.0
stowed:      # PAL's "home" tuck: arm folded beside the torso, inside the footprint
  torso_lift_joint: 0.15
  arm_1_joint: 0.20
  arm_2_joint: -1.34
  arm_3_joint: -0.20
  arm_4_joint: 1.94
  arm_5_joint: -1.57
  arm_6_joint: 1.37
  arm_7_joint: 0.0
# Planning limits, applied in wipecli/robot/model.py: revolute joints
# min(URDF velocity, velocity_max); prismatic joints their URDF velocity.
limits:
  revolute: {velocity_max: 1.0, acceleration: 2.0}     # rad/s, rad/s^2
  prismatic: {acceleration: 0.1}                       # m/s^2
  base: {linear_velocity: 0.5, linear_acceleration: 1.0,   # m/s, m/s^2, forward or reverse
         yaw_velocity: 1.0, yaw_acceleration: 2.0}         # rad/s, rad/s^2

# Fetch joint data for pact-drake, in the order of the plant's positions for the
# 'fetch' model instance (generated from fetch.urdf; keep the two in sync).
# Units: m, rad, m/s, rad/s, N, Nm.
model_instance: fetch
urdf: fetch.urdf
grasp_frame: grasp_frame
joints:
  - {name: base_x, type: prismatic, lower: -50, upper: 50, velocity: 1, effort: 1000}
  - {name: base_y, type: prismatic, lower: -50, upper: 50, velocity: 1, effort: 1000}
  - {name: base_theta, type: revolute, lower: -.inf, upper: .inf, velocity: 1.5, effort: 500}
  - {name: torso_lift_joint, type: prismatic, lower: 0, upper: 0.38615, velocity: 0.1, effort: 450}
  - {name: head_pan_joint, type: revolute, lower: -1.57, upper: 1.57, velocity: 1.57, effort: 0.32}
  - {name: head_tilt_joint, type: revolute, lower: -0.76, upper: 1.45, velocity: 1.57, effort: 0.68}
  - {name: shoulder_pan_joint, type: revolute, lower: -1.6056, upper: 1.6056, velocity: 1.256, effort: 33.82}
  - {name: shoulder_lift_joint, type: revolute, lower: -1.221, upper: 1.518, velocity: 1.454, effort: 131.76}
  - {name: upperarm_roll_joint, type: revolute, lower: -3.1416, upper: 3.1416, velocity: 1.571, effort: 76.94}
  - {name: elbow_flex_joint, type: revolute, lower: -2.251, upper: 2.251, velocity: 1.521, effort: 66.18}
  - {name: forearm_roll_joint, type: revolute, lower: -3.1416, upper: 3.1416, velocity: 1.571, effort: 29.35}
  - {name: wrist_flex_joint, type: revolute, lower: -2.16, upper: 2.16, velocity: 2.268, effort: 25.7}
  - {name: wrist_roll_joint, type: revolute, lower: -3.1416, upper: 3.1416, velocity: 2.268, effort: 7.36}
  - {name: l_gripper_finger_joint, type: prismatic, lower: 0, upper: 0.05, velocity: 0.05, effort: 60}
  - {name: r_gripper_finger_joint, type: prismatic, lower: 0, upper: 0.05, velocity: 0.05, effort: 60}
groups:
  base: [base_x, base_y, base_theta]
  torso: [torso_lift_joint]
  head: [head_pan_joint, head_tilt_joint]
  arm: [shoulder_pan_joint, shoulder_lift_joint, upperarm_roll_joint, elbow_flex_joint,
        forearm_roll_joint, wrist_flex_joint, wrist_roll_joint]
  gripper: [l_gripper_finger_joint, r_gripper_finger_joint]
# Named configurations: joint -> value; joints not named are 0.
configurations:
  # Arm tucked over the base (Fetch's tuck pose); collision-free, fingers closed.
  stow: {torso_lift_joint: 0.0, shoulder_pan_joint: 1.32, shoulder_lift_joint: 1.40,
         upperarm_roll_joint: -0.2, elbow_flex_joint: 1.72, forearm_roll_joint: 0.0,
         wrist_flex_joint: 1.66, wrist_roll_joint: 0.0}
  # Arm raised in front, gripper level and open, about 0.87 m ahead at 0.96 m height.
  ready: {torso_lift_joint: 0.2, shoulder_pan_joint: 0.0, shoulder_lift_joint: 0.9,
          upperarm_roll_joint: 0.0, elbow_flex_joint: -1.8, forearm_roll_joint: 0.0,
          wrist_flex_joint: 0.9, wrist_roll_joint: 0.0, l_gripper_finger_joint: 0.05,
          r_gripper_finger_joint: 0.05}
# The differential-drive base (docs/base_motion.md). The planar joints base_x,
# base_y, base_theta carry it in the plant; planned base motion obeys these.
# wheel_separation: the published track width (Fetch base_controller
# track_width, 0.37476 m); wheel_radius from its radians_per_meter (16.5289);
# max_wheel_speed: the Fetch's published top speed, 1.0 m/s, as the ground speed
# of either wheel; max_wheel_accel: not published, the planning default (1 m/s^2).
# max_reverse: the longest straight drive backwards (the Fetch's laser looks ahead).
drive:
  wheel_separation: 0.37476
  wheel_radius: 0.0605
  max_wheel_speed: 1.0
  max_wheel_accel: 1.0
  max_reverse: 1.0

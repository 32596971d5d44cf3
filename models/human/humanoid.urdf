<?xml version="1.0"?>
<!--
  A 1.75 m adult humanoid for pact-drake (kinematic: animated from MotionClips).
  Segment lengths follow standard anthropometric ratios of stature: thigh and shank
  0.43 m, upper arm 0.30 m, forearm 0.25 m, hand 0.18 m, hip to shoulder 0.47 m.
  The pelvis is a floating base whose frame sits at the hip-joint centre; standing
  upright with straight legs the pelvis frame is 0.93 m above the floor (feet flat).
  Joint conventions (all 0 = standing, arms at the sides):
    *_pitch, *_elbow, *_wrist, *_knee: positive = flexion (limb forward/bent),
    spine_pitch / neck_pitch positive = bend forward, *_shoulder_roll positive = arm
    raised sideways (abduction). Frames: x forward, y left, z up.
  Link r_hand is the right hand; its frame is at the wrist and a carried object rides
  at the palm, 0.10 m below it along -z.
-->
<robot name="humanoid" xmlns:drake="http://drake.mit.edu">
  <!-- floating base; frame at the hip-joint centre -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="10"/>
      <inertia ixx="0.11233" ixy="0" ixz="0" iyy="0.060333" iyz="0" izz="0.11867"/>
    </inertial>
    <visual name="pelvis_visual_0">
      <origin xyz="0 0 0.04"/>
      <geometry><box size="0.2 0.32 0.18"/></geometry>
      <material name="pants"><color rgba="0.2 0.22 0.3 1"/></material>
    </visual>
    <collision name="pelvis_collision_0">
      <origin xyz="0 0 0.04"/>
      <geometry><box size="0.2 0.32 0.18"/></geometry>
    </collision>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="26"/>
      <inertia ixx="0.663" ixy="0" ixz="0" iyy="0.48707" iyz="0" izz="0.38567"/>
    </inertial>
    <visual name="torso_visual_0">
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.22 0.36 0.4"/></geometry>
      <material name="shirt"><color rgba="0.25 0.45 0.7 1"/></material>
    </visual>
    <collision name="torso_collision_0">
      <origin xyz="0 0 0.2"/>
      <geometry><box size="0.22 0.36 0.4"/></geometry>
    </collision>
  </link>
  <joint name="spine_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1.5" velocity="10" effort="1000"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.02 0 0.14"/>
      <mass value="5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.025" iyz="0" izz="0.02"/>
    </inertial>
    <visual name="head_visual_0">
      <origin xyz="0 0 0.04"/>
      <geometry><drake:capsule radius="0.05" length="0.08"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="head_collision_0">
      <origin xyz="0 0 0.04"/>
      <geometry><drake:capsule radius="0.05" length="0.08"/></geometry>
    </collision>
    <visual name="head_visual_1">
      <origin xyz="0.02 0 0.18"/>
      <geometry><sphere radius="0.11"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="head_collision_1">
      <origin xyz="0.02 0 0.18"/>
      <geometry><sphere radius="0.11"/></geometry>
    </collision>
  </link>
  <joint name="neck_pitch" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.42"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" velocity="10" effort="1000"/>
  </joint>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual name="l_shoulder_visual_0">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="shirt"><color rgba="0.25 0.45 0.7 1"/></material>
    </visual>
    <collision name="l_shoulder_collision_0">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0 0.2 0.36"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0" upper="3.1" velocity="10" effort="1000"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="2"/>
      <inertia ixx="0.016012" ixy="0" ixz="0" iyy="0.016012" iyz="0" izz="0.002025"/>
    </inertial>
    <visual name="l_upper_arm_visual_0">
      <origin xyz="0 0 -0.15"/>
      <geometry><drake:capsule radius="0.045" length="0.21"/></geometry>
      <material name="shirt"><color rgba="0.25 0.45 0.7 1"/></material>
    </visual>
    <collision name="l_upper_arm_collision_0">
      <origin xyz="0 0 -0.15"/>
      <geometry><drake:capsule radius="0.045" length="0.21"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="2.6" velocity="10" effort="1000"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.125"/>
      <mass value="1.2"/>
      <inertia ixx="0.00673" ixy="0" ixz="0" iyy="0.00673" iyz="0" izz="0.00096"/>
    </inertial>
    <visual name="l_forearm_visual_0">
      <origin xyz="0 0 -0.125"/>
      <geometry><drake:capsule radius="0.04" length="0.17"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="l_forearm_collision_0">
      <origin xyz="0 0 -0.125"/>
      <geometry><drake:capsule radius="0.04" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.6" velocity="10" effort="1000"/>
  </joint>
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.5"/>
      <inertia ixx="0.001401" ixy="0" ixz="0" iyy="0.0016875" iyz="0" izz="0.00038854"/>
    </inertial>
    <visual name="l_hand_visual_0">
      <origin xyz="0 0 -0.09"/>
      <geometry><box size="0.09 0.035 0.18"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="l_hand_collision_0">
      <origin xyz="0 0 -0.09"/>
      <geometry><box size="0.09 0.035 0.18"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.25"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="10" effort="1000"/>
  </joint>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.215"/>
      <mass value="7"/>
      <inertia ixx="0.1177" ixy="0" ixz="0" iyy="0.1177" iyz="0" izz="0.019688"/>
    </inertial>
    <visual name="l_thigh_visual_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.075" length="0.28"/></geometry>
      <material name="pants"><color rgba="0.2 0.22 0.3 1"/></material>
    </visual>
    <collision name="l_thigh_collision_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.075" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="l_thigh"/>
    <origin xyz="0 0.09 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="2.3" velocity="10" effort="1000"/>
  </joint>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.215"/>
      <mass value="3.5"/>
      <inertia ixx="0.056576" ixy="0" ixz="0" iyy="0.056576" iyz="0" izz="0.0052937"/>
    </inertial>
    <visual name="l_shank_visual_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.055" length="0.32"/></geometry>
      <material name="pants"><color rgba="0.2 0.22 0.3 1"/></material>
    </visual>
    <collision name="l_shank_collision_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.055" length="0.32"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.43"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" velocity="10" effort="1000"/>
  </joint>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.05 0 -0.035"/>
      <mass value="1"/>
      <inertia ixx="0.0012417" ixy="0" ixz="0" iyy="0.0056167" iyz="0" izz="0.0060417"/>
    </inertial>
    <visual name="l_foot_visual_0">
      <origin xyz="0.05 0 -0.035"/>
      <geometry><box size="0.25 0.1 0.07"/></geometry>
      <material name="shoe"><color rgba="0.15 0.12 0.1 1"/></material>
    </visual>
    <collision name="l_foot_collision_0">
      <origin xyz="0.05 0 -0.035"/>
      <geometry><box size="0.25 0.1 0.07"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle" type="fixed">
    <parent link="l_shank"/>
    <child link="l_foot"/>
    <origin xyz="0 0 -0.43"/>
  </joint>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual name="r_shoulder_visual_0">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="shirt"><color rgba="0.25 0.45 0.7 1"/></material>
    </visual>
    <collision name="r_shoulder_collision_0">
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="0 -0.2 0.36"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0" upper="3.1" velocity="10" effort="1000"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="2"/>
      <inertia ixx="0.016012" ixy="0" ixz="0" iyy="0.016012" iyz="0" izz="0.002025"/>
    </inertial>
    <visual name="r_upper_arm_visual_0">
      <origin xyz="0 0 -0.15"/>
      <geometry><drake:capsule radius="0.045" length="0.21"/></geometry>
      <material name="shirt"><color rgba="0.25 0.45 0.7 1"/></material>
    </visual>
    <collision name="r_upper_arm_collision_0">
      <origin xyz="0 0 -0.15"/>
      <geometry><drake:capsule radius="0.045" length="0.21"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.3" upper="2.6" velocity="10" effort="1000"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.125"/>
      <mass value="1.2"/>
      <inertia ixx="0.00673" ixy="0" ixz="0" iyy="0.00673" iyz="0" izz="0.00096"/>
    </inertial>
    <visual name="r_forearm_visual_0">
      <origin xyz="0 0 -0.125"/>
      <geometry><drake:capsule radius="0.04" length="0.17"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="r_forearm_collision_0">
      <origin xyz="0 0 -0.125"/>
      <geometry><drake:capsule radius="0.04" length="0.17"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="2.6" velocity="10" effort="1000"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.09"/>
      <mass value="0.5"/>
      <inertia ixx="0.001401" ixy="0" ixz="0" iyy="0.0016875" iyz="0" izz="0.00038854"/>
    </inertial>
    <visual name="r_hand_visual_0">
      <origin xyz="0 0 -0.09"/>
      <geometry><box size="0.09 0.035 0.18"/></geometry>
      <material name="skin"><color rgba="0.87 0.72 0.6 1"/></material>
    </visual>
    <collision name="r_hand_collision_0">
      <origin xyz="0 0 -0.09"/>
      <geometry><box size="0.09 0.035 0.18"/></geometry>
    </collision>
  </link>
  <joint name="r_wrist" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.25"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="10" effort="1000"/>
  </joint>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.215"/>
      <mass value="7"/>
      <inertia ixx="0.1177" ixy="0" ixz="0" iyy="0.1177" iyz="0" izz="0.019688"/>
    </inertial>
    <visual name="r_thigh_visual_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.075" length="0.28"/></geometry>
      <material name="pants"><color rgba="0.2 0.22 0.3 1"/></material>
    </visual>
    <collision name="r_thigh_collision_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.075" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="r_thigh"/>
    <origin xyz="0 -0.09 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="2.3" velocity="10" effort="1000"/>
  </joint>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.215"/>
      <mass value="3.5"/>
      <inertia ixx="0.056576" ixy="0" ixz="0" iyy="0.056576" iyz="0" izz="0.0052937"/>
    </inertial>
    <visual name="r_shank_visual_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.055" length="0.32"/></geometry>
      <material name="pants"><color rgba="0.2 0.22 0.3 1"/></material>
    </visual>
    <collision name="r_shank_collision_0">
      <origin xyz="0 0 -0.215"/>
      <geometry><drake:capsule radius="0.055" length="0.32"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.43"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.5" velocity="10" effort="1000"/>
  </joint>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.05 0 -0.035"/>
      <mass value="1"/>
      <inertia ixx="0.0012417" ixy="0" ixz="0" iyy="0.0056167" iyz="0" izz="0.0060417"/>
    </inertial>
    <visual name="r_foot_visual_0">
      <origin xyz="0.05 0 -0.035"/>
      <geometry><box size="0.25 0.1 0.07"/></geometry>
      <material name="shoe"><color rgba="0.15 0.12 0.1 1"/></material>
    </visual>
    <collision name="r_foot_collision_0">
      <origin xyz="0.05 0 -0.035"/>
      <geometry><box size="0.25 0.1 0.07"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle" type="fixed">
    <parent link="r_shank"/>
    <child link="r_foot"/>
    <origin xyz="0 0 -0.43"/>
  </joint>
</robot>

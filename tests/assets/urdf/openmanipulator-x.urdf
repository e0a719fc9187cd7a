<?xml version="1.0"?>
<!-- An OpenMANIPULATOR-X-like arm (deploy/scenes/openmanipulator-x.json's arm) as URDF, for the
     importer's test (docs/urdf.md). Like the scene, it keeps the three pitch joints of the real
     arm (joint2..joint4, hinges about y) and leaves out the base yaw joint1 and the gripper;
     links are uniform boxes 3 cm wide with the scene's lengths and masses, torque limit 4.1 N m
     (effort: XM430-W350 stall torque at 12 V), joint damping 0.02 N m s/rad. velocity 10 rad/s is
     the scene's default (it bounds velocity motors only; the XM430's no-load speed is lower).
     A world link with a fixed joint and an end-effector frame show the parts the importer
     folds into the pedestal or ignores. -->
<robot name="omx">
  <link name="world"/>
  <joint name="world_fixed" type="fixed">
    <parent link="world"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <visual>
      <origin xyz="0 0 0.0385" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.077"/></geometry>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.077" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="4.1" velocity="10.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <mass value="0.138"/>
      <inertia ixx="0.00020470000000000004" ixy="0" ixz="0" iyy="0.00020470000000000004" iyz="0" izz="2.0700000000000002e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.13"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.13"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.4" effort="4.1" velocity="10.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.062" rpy="0 0 0"/>
      <mass value="0.133"/>
      <inertia ixx="0.00018039233333333332" ixy="0" ixz="0" iyy="0.00018039233333333332" iyz="0" izz="1.995e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.062" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.124"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.062" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.124"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_gripper"/>
    <origin xyz="0 0 0.124" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7" upper="1.97" effort="4.1" velocity="10.0"/>
    <dynamics damping="0.02" friction="0"/>
  </joint>
  <link name="wrist_gripper">
    <inertial>
      <origin xyz="0 0 0.063" rpy="0 0 0"/>
      <mass value="0.144"/>
      <inertia ixx="0.000201312" ixy="0" ixz="0" iyy="0.000201312" iyz="0" izz="2.1599999999999996e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.063" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.126"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.063" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.126"/></geometry>
    </collision>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="wrist_gripper"/>
    <child link="end_effector_link"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
  <link name="end_effector_link"/>
</robot>

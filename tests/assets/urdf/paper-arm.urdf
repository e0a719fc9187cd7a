<?xml version="1.0"?>
<!-- The paper's 3-link arm (deploy/scenes/paper-config1.json's arm) written as URDF, for the
     importer's test (docs/urdf.md): a 3 m pedestal S0, links L0, L1, L2 of 6, 6 and 3 m, 1 kg
     each, uniform boxes 0.2 m wide along their z axes, hinges about y limited to +-pi/2, torque
     limits 2000 / 1000 / 500 N m (effort). The velocity limit 10 rad/s is the scene's default
     (it bounds velocity motors only). Inertias are those of the uniform boxes, printed to 17
     significant digits. -->
<robot name="arm">
  <link name="S0">
    <visual>
      <origin xyz="0 0 1.5" rpy="0 0 0"/>
      <geometry><box size="0.3 0.3 3"/></geometry>
    </visual>
  </link>
  <joint name="J0" type="revolute">
    <parent link="S0"/>
    <child link="L0"/>
    <origin xyz="0 0 3.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="2000.0" velocity="10.0"/>
  </joint>
  <link name="L0">
    <inertial>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="3.0033333333333334" ixy="0" ixz="0" iyy="3.0033333333333334" iyz="0" izz="0.006666666666666668"/>
    </inertial>
    <visual>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 6.0"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 6.0"/></geometry>
    </collision>
  </link>
  <joint name="J1" type="revolute">
    <parent link="L0"/>
    <child link="L1"/>
    <origin xyz="0 0 6.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000.0" velocity="10.0"/>
  </joint>
  <link name="L1">
    <inertial>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="3.0033333333333334" ixy="0" ixz="0" iyy="3.0033333333333334" iyz="0" izz="0.006666666666666668"/>
    </inertial>
    <visual>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 6.0"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 3.0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 6.0"/></geometry>
    </collision>
  </link>
  <joint name="J2" type="revolute">
    <parent link="L1"/>
    <child link="L2"/>
    <origin xyz="0 0 6.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="500.0" velocity="10.0"/>
  </joint>
  <link name="L2">
    <inertial>
      <origin xyz="0 0 1.5" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.7533333333333333" ixy="0" ixz="0" iyy="0.7533333333333333" iyz="0" izz="0.006666666666666668"/>
    </inertial>
    <visual>
      <origin xyz="0 0 1.5" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 3.0"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 1.5" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 3.0"/></geometry>
    </collision>
  </link>
</robot>

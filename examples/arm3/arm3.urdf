<?xml version="1.0"?>
<!-- A small 3-joint arm (yaw, shoulder, elbow) for lyapcert's examples and tests: a base turning about the
     vertical, two links swinging in the vertical plane, a massless tool frame at the tip. Numbers in SI units. -->
<robot name="arm3">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <mass value="2.0"/>
      <origin xyz="0 0 0.02"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <joint name="yaw" type="continuous">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="turret">
    <inertial>
      <mass value="1.2"/>
      <origin xyz="0.01 0 0.05" rpy="0 0 0"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0.0001" iyy="0.005" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.05 0.1" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="2"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <mass value="1.5"/>
      <origin xyz="0 0 0.2" rpy="0 0.05 0"/>
      <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.021" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="2.8" effort="30" velocity="2.5"/>
  </joint>
  <link name="forearm">
    <inertial>
      <mass value="0.8"/>
      <origin xyz="0.005 0 0.15"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.0082" iyz="0.0003" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0 0 0.3" rpy="0 1.5707963267949 0"/>
  </joint>
  <link name="tool"/>
</robot>

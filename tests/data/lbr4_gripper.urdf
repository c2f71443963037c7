<?xml version="1.0"?>
<!--
  Test fixture (BSD-3-Clause, part of hitask): the built-in LBR IV (robots/data/lbr4.urdf) with a
  camera on link_7 beside the flange and a two-finger gripper (two prismatic joints) on the
  flange. The tree branches at link_7 and at the gripper.
-->
<robot name="lbr4_gripper">
  <link name="link_0">
    <!-- approximate: the base is fixed and does not enter the chain dynamics -->
    <inertial><origin xyz="0 0 0.06" rpy="0 0 0"/><mass value="3.6"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="A1" type="revolute">
    <parent link="link_0"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.3105" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.9198621771937625" effort="176"/>
    <!-- limits: +-170 deg, 110 deg/s, 176 Nm -->
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 -0.1105 0" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.0204892" ixy="0" ixz="0" iyy="0.00414" iyz="0" izz="0.0204892"/>
    </inertial>
  </link>
  <joint name="A2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.9198621771937625" effort="176"/>
    <!-- limits: +-120 deg, 110 deg/s, 176 Nm -->
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.0995" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.00973667" ixy="0" ixz="0" iyy="0.00973667" iyz="0" izz="0.00414"/>
    </inertial>
  </link>
  <joint name="E1" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.234021442552742" effort="100"/>
    <!-- limits: +-170 deg, 128 deg/s, 100 Nm -->
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0.1005 0" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.00973667" ixy="0" ixz="0" iyy="0.00414" iyz="0" izz="0.00973667"/>
    </inertial>
  </link>
  <joint name="A3" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.234021442552742" effort="100"/>
    <!-- limits: +-120 deg, 128 deg/s, 100 Nm -->
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.0995" rpy="0 0 0"/>
      <mass value="2.3"/>
      <inertia ixx="0.00935813" ixy="0" ixz="0" iyy="0.00935813" iyz="0" izz="0.00414"/>
    </inertial>
  </link>
  <joint name="A4" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.39" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.5604716740684323" effort="100"/>
    <!-- limits: +-170 deg, 204 deg/s, 100 Nm -->
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 -0.1005 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00651" ixy="0" ixz="0" iyy="0.00288" iyz="0" izz="0.00651"/>
    </inertial>
  </link>
  <joint name="A5" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="3.2114058236695664" effort="38"/>
    <!-- limits: +-120 deg, 184 deg/s, 38 Nm -->
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0026" iyz="0" izz="0.0027"/>
    </inertial>
  </link>
  <joint name="A6" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="3.2114058236695664" effort="38"/>
    <!-- limits: +-170 deg, 184 deg/s, 38 Nm -->
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.11"/>
      <inertia ixx="5.225e-05" ixy="0" ixz="0" iyy="5.225e-05" iyz="0" izz="8.8e-05"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
  <!-- Test fixture: a camera on link_7 beside the flange, and a two-finger gripper on the
       flange. The tree branches at link_7 (camera, flange) and at the gripper (two fingers). -->
  <joint name="camera_joint" type="fixed">
    <parent link="link_7"/>
    <child link="camera"/>
    <origin xyz="0.05 0 -0.02" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="2e-05" iyz="0" izz="2e-05"/>
    </inertial>
    <visual><geometry><box size="0.03 0.03 0.02"/></geometry></visual>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="flange"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.01" rpy="0 0 0.7853981633974483"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/>
    </inertial>
    <visual><origin xyz="0 0 0.03"/><geometry><box size="0.06 0.1 0.06"/></geometry></visual>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper"/>
    <child link="finger_left"/>
    <origin xyz="0 0.01 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.1" effort="40"/>
  </joint>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="2e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.02 0.01 0.04"/></geometry></visual>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.01 0.07" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.1" effort="40"/>
  </joint>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="2e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.02 0.01 0.04"/></geometry></visual>
  </link>
ange"/>
</robot>

<?xml version="1.0"?>
<!--
  KUKA LBR IV (LWR 4) for hitask. BSD-3-Clause, part of hitask.

  Kinematics: exact, from standard Denavit-Hartenberg parameters (a = 0, theta offsets = 0)
    alpha = +pi/2, -pi/2, -pi/2, +pi/2, +pi/2, -pi/2, 0
    d     = 0.3105, 0, 0.400, 0, 0.390, 0, 0.078 m
  converted so that the frame of link_i is DH frame i: joint i has origin xyz = (0, 0, d_i),
  rpy = (alpha_i, 0, 0) and axis (0, sin alpha_i, cos alpha_i) in that joint frame. At q = 0 the
  arm points straight up, the joint axes are z, -y, z, +y, z, -y, z in base axes and the flange
  (link "flange" = DH frame 7) is at (0, 0, 1.1785) m with the base orientation.

  Limits: position, velocity and torque ("effort") from the LBR IV datasheet. URDF has no
  acceleration limit; hitask leaves it unlimited (set it with KdlRobot::set_limits).

  Inertial data: APPROXIMATE. Public inertial data for the LBR IV is poor. Masses 2.3, 2.3, 2.3,
  2.3, 1.6, 1.5, 0.11 kg for links 1-7, centres of mass on the link axes between the joints,
  inertias of solid cylinders (radius 0.06 m, 0.04 m for the flange link). Good enough for
  simulation, not for model-based torque control of the real arm.
-->
<robot name="lbr4">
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
</robot>

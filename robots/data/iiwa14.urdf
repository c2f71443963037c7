<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 for hitask. BSD-3-Clause, part of hitask.

  Kinematics: exact, from standard Denavit-Hartenberg parameters (a = 0, theta offsets = 0)
    alpha = -pi/2, +pi/2, +pi/2, -pi/2, -pi/2, +pi/2, 0
    d     = 0.36, 0, 0.42, 0, 0.40, 0, 0.126 m
  converted so that the frame of link_i is DH frame i: joint i has origin xyz = (0, 0, d_i),
  rpy = (alpha_i, 0, 0) and axis (0, sin alpha_i, cos alpha_i) in that joint frame. At q = 0 the
  arm points straight up, the joint axes are z, +y, z, -y, z, +y, z in base axes and the flange
  is at (0, 0, 1.306) m.

  Limits: position, velocity and torque ("effort") from the iiwa 14 R820 datasheet. URDF has no
  acceleration limit; hitask leaves it unlimited (set it with KdlRobot::set_limits).

  Inertial data: APPROXIMATE. The datasheet total of about 29.5 kg is split over the base
  (6.2 kg) and links 1-7 (5.0, 5.0, 3.8, 3.8, 2.6, 2.4, 0.7 kg); centres of mass on the link axes
  between the joints, inertias of solid cylinders (radius 0.07 m, 0.045 m for link 7). Good enough
  for simulation, not for model-based torque control of the real arm.
-->
<robot name="iiwa14">
  <link name="link_0">
    <!-- approximate: the base is fixed and does not enter the chain dynamics -->
    <inertial><origin xyz="0 0 0.06" rpy="0 0 0"/><mass value="6.2"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="A1" type="revolute">
    <parent link="link_0"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.36" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.4835298641951802" effort="320"/>
    <!-- limits: +-170 deg, 85 deg/s, 320 Nm -->
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0.11 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.060125" ixy="0" ixz="0" iyy="0.01225" iyz="0" izz="0.060125"/>
    </inertial>
  </link>
  <joint name="A2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.4835298641951802" effort="320"/>
    <!-- limits: +-120 deg, 85 deg/s, 320 Nm -->
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0 0 0.105" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0245" ixy="0" ixz="0" iyy="0.0245" iyz="0" izz="0.01225"/>
    </inertial>
  </link>
  <joint name="A3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.42" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.7453292519943295" effort="176"/>
    <!-- limits: +-170 deg, 100 deg/s, 176 Nm -->
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 -0.105 0" rpy="0 0 0"/>
      <mass value="3.8"/>
      <inertia ixx="0.01862" ixy="0" ixz="0" iyy="0.00931" iyz="0" izz="0.01862"/>
    </inertial>
  </link>
  <joint name="A4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.3089969389957472" effort="176"/>
    <!-- limits: +-120 deg, 75 deg/s, 176 Nm -->
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.8"/>
      <inertia ixx="0.0173217" ixy="0" ixz="0" iyy="0.0173217" iyz="0" izz="0.00931"/>
    </inertial>
  </link>
  <joint name="A5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.2689280275926285" effort="110"/>
    <!-- limits: +-170 deg, 130 deg/s, 110 Nm -->
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0.1 0" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0118517" ixy="0" ixz="0" iyy="0.00637" iyz="0" izz="0.0118517"/>
    </inertial>
  </link>
  <joint name="A6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.356194490192345" effort="40"/>
    <!-- limits: +-120 deg, 135 deg/s, 40 Nm -->
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.00494" ixy="0" ixz="0" iyy="0.00494" iyz="0" izz="0.00588"/>
    </inertial>
  </link>
  <joint name="A7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="2.356194490192345" effort="40"/>
    <!-- limits: +-175 deg, 135 deg/s, 40 Nm -->
  </joint>
  <link name="link_7">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000500208" ixy="0" ixz="0" iyy="0.000500208" iyz="0" izz="0.00070875"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
</robot>

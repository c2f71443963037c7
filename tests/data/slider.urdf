<?xml version="1.0"?>
<!--
  A turntable, a prismatic slide and a wrist: the joint kinds whose units differ (rad and m).
  Test fixture of tests/apps/joint_units_run_test.cpp. BSD-3-Clause, part of hitask.
-->
<robot name="slider">
  <link name="base"/>
  <link name="turntable">
    <inertial><origin xyz="0 0 0.05"/><mass value="3"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="carriage">
    <inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="hand">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="turntable"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="1.5" effort="50"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="turntable"/><child link="carriage"/><origin xyz="0 0 0.2"/><axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" velocity="0.3" effort="200"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="carriage"/><child link="hand"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="20"/>
  </joint>
</robot>

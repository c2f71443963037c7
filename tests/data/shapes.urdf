<?xml version="1.0"?>
<!--
  A three-joint arm whose links carry every primitive visual the viewer draws (box, cylinder,
  sphere), a mesh visual (skipped: the viewer only reads primitives) and a link without visuals
  (drawn as a capsule). Test fixture of tests/apps/view_page_test.cpp. BSD-3-Clause, part of hitask.
-->
<robot name="shapes">
  <link name="base">
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.3 0.2 0.1"/></geometry></visual>
  </link>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0 0 0.2" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></visual>
  </link>
  <link name="elbow">
    <inertial><origin xyz="0 0 0.15"/><mass value="1.5"/><inertia ixx="0.012" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.003"/></inertial>
    <visual><geometry><sphere radius="0.07"/></geometry></visual>
    <visual><origin xyz="0 0 0.15"/><geometry><mesh filename="package://shapes/forearm.stl"/></geometry></visual>
  </link>
  <link name="hand">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="finger">
    <visual><origin xyz="0 0 0.04" rpy="0 0 0.5"/><geometry><box size="0.06 0.02 0.08"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="1.5" effort="50"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper"/><child link="elbow"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="40"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="elbow"/><child link="hand"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="20"/>
  </joint>
  <joint name="hand_to_finger" type="fixed">
    <parent link="hand"/><child link="finger"/><origin xyz="0 0 0.08"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- Fuzzer seed: a 3-joint arm with a fixed flange that carries mass and a massless tool frame. -->
<robot name="fuzz_arm">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="1e-2" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-3"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0" rpy="0 0 0"/><mass value="0.8"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="8e-3" iyz="0" izz="8e-3"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="0.4"/><inertia ixx="5e-4" ixy="0" ixz="0" iyy="2e-3" iyz="0" izz="2e-3"/></inertial></link>
  <link name="flange"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="20" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="5" velocity="3"/></joint>
  <joint name="mount" type="fixed"><parent link="l3"/><child link="flange"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>
  <joint name="tcp" type="fixed"><parent link="flange"/><child link="tool"/><origin xyz="0.05 0 0" rpy="0 0 0"/></joint>
</robot>

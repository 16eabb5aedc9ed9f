<?xml version="1.0"?>
<!-- A 7-joint arm with the kinematics of a KUKA LBR iiwa 14 R820 (joint spacings and limits of its data
     sheet). Masses and inertias are estimates (uniform cylinders of plausible size), not the
     manufacturer's. A tool point 0.1 m past the flange and a two-finger gripper branch that an import
     of the arm leaves out. -->
<robot name="iiwa14_like">
  <link name="iiwa_link_0"><inertial><origin xyz="-0.1 0 0.07" rpy="0 0 0"/><mass value="5.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/></inertial></link>
  <link name="iiwa_link_1"><inertial><origin xyz="0 -0.03 0.12" rpy="0 0 0"/><mass value="4.0"/><inertia ixx="0.0182333" ixy="0" ixz="0" iyy="0.0182333" iyz="0" izz="0.0098"/></inertial></link>
  <joint name="iiwa_joint_1" type="revolute"><parent link="iiwa_link_0"/><child link="iiwa_link_1"/><origin xyz="0.0 0.0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.967060" upper="2.967060" effort="320" velocity="1.483530"/></joint>
  <link name="iiwa_link_2"><inertial><origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/><mass value="4.0"/><inertia ixx="0.0182333" ixy="0" ixz="0" iyy="0.0098" iyz="0" izz="0.0182333"/></inertial></link>
  <joint name="iiwa_joint_2" type="revolute"><parent link="iiwa_link_1"/><child link="iiwa_link_2"/><origin xyz="0.0 0.0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/><limit lower="-2.094395" upper="2.094395" effort="320" velocity="1.483530"/></joint>
  <link name="iiwa_link_3"><inertial><origin xyz="0 0.03 0.13" rpy="0 0 0"/><mass value="3.0"/><inertia ixx="0.0131688" ixy="0" ixz="0" iyy="0.0131688" iyz="0" izz="0.0063375"/></inertial></link>
  <joint name="iiwa_joint_3" type="revolute"><parent link="iiwa_link_2"/><child link="iiwa_link_3"/><origin xyz="0.0 0.2045 0.0" rpy="1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/><limit lower="-2.967060" upper="2.967060" effort="176" velocity="1.745329"/></joint>
  <link name="iiwa_link_4"><inertial><origin xyz="0 0.067 0.034" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.00972" ixy="0" ixz="0" iyy="0.00486" iyz="0" izz="0.00972"/></inertial></link>
  <joint name="iiwa_joint_4" type="revolute"><parent link="iiwa_link_3"/><child link="iiwa_link_4"/><origin xyz="0.0 0.0 0.2155" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.094395" upper="2.094395" effort="176" velocity="1.308997"/></joint>
  <link name="iiwa_link_5"><inertial><origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/><mass value="1.7"/><inertia ixx="0.00587562" ixy="0" ixz="0" iyy="0.00587562" iyz="0" izz="0.00257125"/></inertial></link>
  <joint name="iiwa_joint_5" type="revolute"><parent link="iiwa_link_4"/><child link="iiwa_link_5"/><origin xyz="0.0 0.1845 0.0" rpy="-1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 1"/><limit lower="-2.967060" upper="2.967060" effort="110" velocity="2.268928"/></joint>
  <link name="iiwa_link_6"><inertial><origin xyz="0 0.0006 0.0004" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.002625" ixy="0" ixz="0" iyy="0.00225" iyz="0" izz="0.002625"/></inertial></link>
  <joint name="iiwa_joint_6" type="revolute"><parent link="iiwa_link_5"/><child link="iiwa_link_6"/><origin xyz="0.0 0.0 0.2155" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.094395" upper="2.094395" effort="40" velocity="2.356194"/></joint>
  <link name="iiwa_link_7"><inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.00016" iyz="0" izz="0.00024"/></inertial></link>
  <joint name="iiwa_joint_7" type="revolute"><parent link="iiwa_link_6"/><child link="iiwa_link_7"/><origin xyz="0.0 0.081 0.0" rpy="-1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 1"/><limit lower="-3.054326" upper="3.054326" effort="40" velocity="2.356194"/></joint>
  <link name="iiwa_link_ee"><inertial><origin xyz="0 0 0.01" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1.5e-4"/></inertial></link>
  <joint name="iiwa_joint_ee" type="fixed"><parent link="iiwa_link_7"/><child link="iiwa_link_ee"/><origin xyz="0 0 0.045" rpy="0 0 0"/></joint>
  <link name="tool_point"/>
  <joint name="tool_joint" type="fixed"><parent link="iiwa_link_ee"/><child link="tool_point"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
  <link name="finger_left"><inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="2e-6"/></inertial></link>
  <joint name="finger_left_joint" type="prismatic"><parent link="iiwa_link_ee"/><child link="finger_left"/><origin xyz="0 0.02 0.02" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="finger_right"><inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="2e-6"/></inertial></link>
  <joint name="finger_right_joint" type="prismatic"><parent link="iiwa_link_ee"/><child link="finger_right"/><origin xyz="0 -0.02 0.02" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
</robot>

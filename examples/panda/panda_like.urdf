<?xml version="1.0"?>
<!-- A 7-joint arm with the joint frames and limits of the Franka Emika Panda as Franka documents them
     (joint origins, position, speed and torque limits). Masses and inertias are estimates (uniform
     cylinders of about the links' size), not Franka's: this is a Panda-like arm, not a model of the
     robot. A hand with two fingers hangs off the flange; the tool point is 0.1034 m past the hand. -->
<robot name="panda_like">
  <link name="panda_link0"><inertial><origin xyz="-0.04 0 0.05" rpy="0 0 0"/><mass value="2.9"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="panda_link1"><inertial><origin xyz="0.0 -0.04 -0.07" rpy="0 0 0"/><mass value="4.97"/><inertia ixx="0.0369437" ixy="0" ixz="0" iyy="0.0369437" iyz="0" izz="0.008946"/></inertial></link>
  <joint name="panda_joint1" type="revolute"><parent link="panda_link0"/><child link="panda_link1"/><origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link2"><inertial><origin xyz="0.0 -0.07 0.03" rpy="0 0 0"/><mass value="0.65"/><inertia ixx="0.00275167" ixy="0" ixz="0" iyy="0.00117" iyz="0" izz="0.00275167"/></inertial></link>
  <joint name="panda_joint2" type="revolute"><parent link="panda_link1"/><child link="panda_link2"/><origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/></joint>
  <link name="panda_link3"><inertial><origin xyz="0.03 0.04 -0.07" rpy="0 0 0"/><mass value="3.23"/><inertia ixx="0.0240097" ixy="0" ixz="0" iyy="0.0240097" iyz="0" izz="0.005814"/></inertial></link>
  <joint name="panda_joint3" type="revolute"><parent link="panda_link2"/><child link="panda_link3"/><origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/></joint>
  <link name="panda_link4"><inertial><origin xyz="-0.05 0.1 0.03" rpy="0 0 0"/><mass value="3.59"/><inertia ixx="0.020463" ixy="0" ixz="0" iyy="0.006462" iyz="0" izz="0.020463"/></inertial></link>
  <joint name="panda_joint4" type="revolute"><parent link="panda_link3"/><child link="panda_link4"/><origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/></joint>
  <link name="panda_link5"><inertial><origin xyz="0.0 0.04 -0.11" rpy="0 0 0"/><mass value="1.23"/><inertia ixx="0.00999375" ixy="0" ixz="0" iyy="0.00999375" iyz="0" izz="0.0015375"/></inertial></link>
  <joint name="panda_joint5" type="revolute"><parent link="panda_link4"/><child link="panda_link5"/><origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/></joint>
  <link name="panda_link6"><inertial><origin xyz="0.05 -0.01 0.0" rpy="0 0 0"/><mass value="1.67"/><inertia ixx="0.0020875" ixy="0" ixz="0" iyy="0.00304775" iyz="0" izz="0.00304775"/></inertial></link>
  <joint name="panda_joint6" type="revolute"><parent link="panda_link5"/><child link="panda_link6"/><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/></joint>
  <link name="panda_link7"><inertial><origin xyz="0.01 0.0 0.08" rpy="0 0 0"/><mass value="0.74"/><inertia ixx="0.000690667" ixy="0" ixz="0" iyy="0.000690667" iyz="0" izz="0.000592"/></inertial></link>
  <joint name="panda_joint7" type="revolute"><parent link="panda_link6"/><child link="panda_link7"/><origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/></joint>
  <link name="panda_link8"/>
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/><child link="panda_link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="panda_hand"><inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.73"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/></inertial></link>
  <joint name="panda_hand_joint" type="fixed"><parent link="panda_link8"/><child link="panda_hand"/><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <link name="panda_tcp"/>
  <joint name="panda_tcp_joint" type="fixed"><parent link="panda_hand"/><child link="panda_tcp"/><origin xyz="0 0 0.1034" rpy="0 0 0"/></joint>
  <link name="panda_leftfinger"><inertial><origin xyz="0 0.01 0.02" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-6" ixy="0" ixz="0" iyy="2.4e-6" iyz="0" izz="7.5e-7"/></inertial></link>
  <joint name="panda_finger_joint1" type="prismatic"><parent link="panda_hand"/><child link="panda_leftfinger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="panda_rightfinger"><inertial><origin xyz="0 -0.01 0.02" rpy="0 0 0"/><mass value="0.015"/><inertia ixx="2.4e-6" ixy="0" ixz="0" iyy="2.4e-6" iyz="0" izz="7.5e-7"/></inertial></link>
  <joint name="panda_finger_joint2" type="prismatic"><parent link="panda_hand"/><child link="panda_rightfinger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
</robot>

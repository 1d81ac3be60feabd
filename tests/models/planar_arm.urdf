<?xml version="1.0"?>
<!-- A test model for drake-cable: a planar joint, a prismatic joint along (1, 1, 0) in a rotated frame and a revolute wrist (ball_arm.urdf: the same with a ball wrist). -->
<robot name="planar_test">
  <link name="slider"><inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 -0.3"/><mass value="1"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.001"/></inertial></link>
  <link name="ball_link"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="base_planar" type="planar">
    <parent link="world"/><child link="slider"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.2 -0.3 0.5"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="arm_slide" type="prismatic">
    <parent link="slider"/><child link="arm"/>
    <origin xyz="0.3 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="30" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="arm"/><child link="ball_link"/>
    <origin xyz="0 0 -0.6"/>
    <axis xyz="0 1 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="t1"><actuator name="a1"/><joint name="arm_slide"/><mechanicalReduction>1</mechanicalReduction></transmission>
</robot>

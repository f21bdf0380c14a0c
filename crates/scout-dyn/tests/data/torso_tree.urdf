<?xml version="1.0"?>
<!-- A small dual-arm robot on a waist joint, a kinematic tree whose arms share
     the waist: written for the scout-dyn tests (Pinocchio reference in
     pinocchio_robots.json). It exercises a floating root joint held fixed, a
     shared joint, a head locked by name at a value, a finger locked by default
     (0 clamped into its limits), a mimic finger, a massless tool frame, a
     continuous and a prismatic arm joint, rotated inertials and non-unit axes,
     and tags the dynamics ignore. -->
<robot name="torso_tree">
  <link name="world"/>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="base_float" type="floating">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0 0 0.3"/>
    
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 0.02 0.25" rpy="0.1 -0.2 0.3"/>
      <mass value="3.0"/>
      <inertia ixx="0.08" ixy="0.001" ixz="-0.002" iyy="0.07" iyz="0.003" izz="0.03"/>
    </inertial>
    <visual><geometry><mesh filename="package://torso_tree/meshes/torso.stl"/></geometry></visual>
    <collision><geometry><box size="0.2 0.3 0.5"/></geometry></collision>
  </link>
  <joint name="waist" type="revolute">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 2"/><limit lower="-1.5" upper="1.5" effort="80" velocity="1.0"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.03 0 0.08" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="20" velocity="2.0"/>
  </joint>
  <link name="l_shoulder">
    <inertial>
      <origin xyz="0 0.05 0" rpy="0.2 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.003" iyz="0.0001" izz="0.002"/>
    </inertial>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder"/>
    <origin xyz="0.02 0.22 0.45" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="20" velocity="2.0"/>
  </joint>
  <link name="l_upper">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0.1 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0.0005" iyy="0.011" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder"/>
    <child link="l_upper"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="1 0 0.2"/><limit lower="-2.5" upper="2.5" effort="20" velocity="2.0"/>
  </joint>
  <link name="l_slider">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="l_extend" type="prismatic">
    <parent link="l_upper"/>
    <child link="l_slider"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/><limit lower="0.0" upper="0.12" effort="100" velocity="0.3"/>
  </joint>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0.4"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_slider"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.2" rpy="0 -1.2 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="20" velocity="2.0"/>
  </joint>
  <link name="l_wrist">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="l_wrist_roll" type="continuous">
    <parent link="l_forearm"/>
    <child link="l_wrist"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit effort="20" velocity="2.0"/>
  </joint>
  <link name="l_tool"/>
  <joint name="l_tool_joint" type="fixed">
    <parent link="l_wrist"/>
    <child link="l_tool"/>
    <origin xyz="0.06 0.01 0" rpy="0.1 0.2 0.3"/>
    
  </joint>
  <link name="l_finger_a">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <joint name="l_finger_a_joint" type="prismatic">
    <parent link="l_wrist"/>
    <child link="l_finger_a"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="0.01" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <link name="l_finger_b">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <joint name="l_finger_b_joint" type="prismatic">
    <parent link="l_wrist"/>
    <child link="l_finger_b"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-0.05" upper="0.05" effort="10" velocity="0.1"/>
    <mimic joint="l_finger_a_joint" multiplier="-1.5" offset="0.02"/>
  </joint>
  <link name="r_shoulder">
    <inertial>
      <origin xyz="0 -0.05 0" rpy="0.2 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.003" iyz="0.0001" izz="0.002"/>
    </inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder"/>
    <origin xyz="0.02 -0.22 0.45" rpy="-0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="20" velocity="2.0"/>
  </joint>
  <link name="r_upper">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0.1 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0.0005" iyy="0.011" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder"/>
    <child link="r_upper"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="1 0 0.2"/><limit lower="-2.5" upper="2.5" effort="20" velocity="2.0"/>
  </joint>
  <link name="r_slider">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="r_extend" type="prismatic">
    <parent link="r_upper"/>
    <child link="r_slider"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/><limit lower="0.0" upper="0.12" effort="100" velocity="0.3"/>
  </joint>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0.4"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_slider"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.2" rpy="0 -1.2 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="20" velocity="2.0"/>
  </joint>
  <link name="r_wrist">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="r_wrist_roll" type="continuous">
    <parent link="r_forearm"/>
    <child link="r_wrist"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit effort="20" velocity="2.0"/>
  </joint>
  <link name="r_tool"/>
  <joint name="r_tool_joint" type="fixed">
    <parent link="r_wrist"/>
    <child link="r_tool"/>
    <origin xyz="0.06 0.01 0" rpy="0.1 0.2 0.3"/>
    
  </joint>
  <link name="r_finger_a">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <joint name="r_finger_a_joint" type="prismatic">
    <parent link="r_wrist"/>
    <child link="r_finger_a"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="0.01" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <link name="r_finger_b">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <joint name="r_finger_b_joint" type="prismatic">
    <parent link="r_wrist"/>
    <child link="r_finger_b"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/><limit lower="-0.05" upper="0.05" effort="10" velocity="0.1"/>
    <mimic joint="r_finger_a_joint" multiplier="-1.5" offset="0.02"/>
  </joint>
  <transmission name="waist_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="waist"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  </transmission>
  <gazebo reference="torso"><material>Gazebo/Grey</material></gazebo>
</robot>

<?xml version="1.0"?>
<!-- Franka Emika Panda arm (+ optional hand), written for maif from shared/reference/panda_model.toml.
     Joint origins/axes: franka_ros franka_arm.xacro (= modified DH of the Franka docs).
     Limits: Franka docs "Limits for Panda". Inertials of link1..link7: Gaz et al., RA-L 2019, identified
     ("p-hat"); link0/hand/fingers: franka_ros inertial.yaml (not identified).
     Geometry: flat-ended cylinders/boxes fitted to the franka_ros collision meshes (toml [geometry.approx]);
     visual == collision. Joint damping 1.0 N m s/rad as in the Gazebo model of Pezzato et al. / MuJoCo Menagerie.
     Fingers are fixed at opening 0 (the plant holds the hand rigid). -->
<robot name="panda">
  <material name="white"><color rgba="1 1 1 1"/></material>
  <material name="black"><color rgba="0.25 0.25 0.25 1"/></material>
  <material name="grey"><color rgba="0.55 0.55 0.55 1"/></material>
  <link name="link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
    <visual>
      <origin xyz="-0.04125 0.0 0.07" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.2257 0.1893 0.14"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.04125 0.0 0.07" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.2257 0.1893 0.14"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.0685" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.247"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0685" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.247"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 -0.037000000000000005 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.184"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.037000000000000005 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.184"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 -0.18700" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.05000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 -0.12400 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.05000 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link0"/><child link="link1"/>
    <origin xyz="0.0 0.0 0.333" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <visual>
      <origin xyz="0.0 -0.0695 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.249"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.0695 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.249"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.037250000000000005" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.1845"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.037250000000000005" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.1845"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 -0.18900 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.05000 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 -0.05000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.12450" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87.0" velocity="2.175"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.033" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.176"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.033" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.176"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0825 0.028 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.166"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0825 0.028 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.166"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 -0.11600" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.05000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.08250 -0.05000 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.08250 0.10600 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.0 -0.316 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.028" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.166"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.028" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.166"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0825 0.0345 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.179"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="-0.0825 0.0345 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.179"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 -0.05000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.10600" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.08250 -0.05000 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="-0.08250 0.11900 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.0825 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87.0" velocity="2.175"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.2375" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.05500000000000002"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.2375" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.05500000000000002"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.085 -0.105" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.03" length="0.21"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.085 -0.105" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.03" length="0.21"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.07300000000000001 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.052" length="0.114"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.07300000000000001 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.052" length="0.114"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 -0.26000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 -0.21500" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.02100 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0550" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.12500 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0550" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="-0.0825 0.384 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0205" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.048" length="0.07100000000000001"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0205" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.048" length="0.07100000000000001"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.088 0.015500000000000003 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.133"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.088 0.015500000000000003 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.133"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 -0.01000" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0510" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.05100" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0510" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.08800 -0.04600 -0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0480" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.08800 0.07700 0.00000" rpy="-1.5707963267948966 0.0 0.0"/>
      <geometry><cylinder radius="0.0480" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12.0" velocity="2.61"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0795" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.055"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0795" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.055" length="0.055"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.055 0.055 0.086" rpy="0 0 0"/>
      <geometry><sphere radius="0.033"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.055 0.055 0.086" rpy="0 0 0"/>
      <geometry><sphere radius="0.033"/></geometry>
    </collision>
    <!-- dark joint caps (visual only): the real Panda's dark rings at the housing ends -->
    <visual>
      <origin xyz="0.00000 0.00000 0.05700" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0.00000 0.00000 0.10200" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.0580" length="0.0140"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0.088 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
    <dynamics damping="1.0" friction="0.0"/>
  </joint>
  <link name="link8"/>
  <joint name="joint8" type="fixed"><parent link="link7"/><child link="link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <link name="hand">
    <inertial>
      <origin xyz="-0.01 0.0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.0025" iyz="0.0" izz="0.0017"/>
    </inertial>
    <visual>
      <origin xyz="0.0 -0.002 0.02" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.0632 0.204 0.092"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.002 0.02" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.0632 0.204 0.092"/></geometry>
    </collision>
  </link>
  <joint name="hand_joint" type="fixed"><parent link="link8"/><child link="hand"/><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <link name="hand_tcp"/>
  <joint name="hand_tcp_joint" type="fixed"><parent link="hand"/><child link="hand_tcp"/><origin xyz="0 0 0.1034" rpy="0 0 0"/></joint>
  <link name="leftfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0.0" ixz="0.0" iyy="2.375e-06" iyz="0.0" izz="7.5e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0185 0.011" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.015 0.02"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0185 0.011" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.015 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0068 0.0022" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0068 0.0022" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0159 0.02835" rpy="0.5235987755982988 0.0 0.0"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0159 0.02835" rpy="0.5235987755982988 0.0 0.0"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.00758 0.04525" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.00758 0.04525" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
    </collision>
  </link>
  <joint name="leftfinger_joint" type="fixed"><parent link="hand"/><child link="leftfinger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/></joint>
  <link name="rightfinger">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="2.375e-06" ixy="0.0" ixz="0.0" iyy="2.375e-06" iyz="0.0" izz="7.5e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0 -0.0185 0.011" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.015 0.02"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.0185 0.011" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.015 0.02"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 -0.0068 0.0022" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.0068 0.0022" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 -0.0159 0.02835" rpy="-0.5235987755982988 0.0 0.0"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.0159 0.02835" rpy="-0.5235987755982988 0.0 0.0"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 -0.00758 0.04525" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0.0 -0.00758 0.04525" rpy="-0.0 0.0 0.0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
    </collision>
  </link>
  <joint name="rightfinger_joint" type="fixed"><parent link="hand"/><child link="rightfinger"/><origin xyz="0 0 0.0584" rpy="0 0 0"/></joint>
</robot>

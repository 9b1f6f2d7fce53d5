<?xml version="1.0"?>
<!--
  Franka Emika Panda: kinematic chain only (no meshes, visuals, inertials or
  hand), written for sqgrasp from the public modified (Craig) Denavit-Hartenberg
  table of the arm (DESIGN.md section 6), metres and radians:

    joint   a(i-1)     d(i)     alpha(i-1)
    1       0          0.333    0
    2       0          0        -pi/2
    3       0          0.316    pi/2
    4       0.0825     0        pi/2
    5       -0.0825    0.384    -pi/2
    6       0          0        pi/2
    7       0.088      0        pi/2
    flange  0          0.107    0          (fixed)

  Frame convention. Modified DH gives frame i = frame i-1 * RotX(alpha(i-1)) *
  TransX(a(i-1)) * RotZ(q_i) * TransZ(d_i). TransZ commutes with RotZ, so this is
  [RotX(alpha) * TransX(a) * TransZ(d)] * RotZ(q_i): a fixed part, then the joint
  rotation about z, which is exactly a URDF joint. A URDF origin is
  Trans(xyz) * Rot(rpy), and RotX(alpha) * TransX(a) * TransZ(d) =
  Trans(a, -d sin(alpha), d cos(alpha)) * RotX(alpha), so joint i has
  xyz = (a(i-1), -d(i) sin(alpha(i-1)), d(i) cos(alpha(i-1))), rpy = (alpha(i-1), 0, 0)
  and axis z. Hence panda_link0 .. panda_link7 ARE modified-DH frames 0 .. 7,
  and panda_link8 (the flange) is frame 7 * TransZ(0.107). At q = 0 the flange
  is at (0.088, 0, 0.926) in panda_link0, pointing down.

  Limits (public datasheet): q1, q3, q5, q7 in [-2.8973, 2.8973], q2 in
  [-1.7628, 1.7628], q4 in [-3.0718, -0.0698], q6 in [-0.0175, 3.7525]; efforts
  87 N m (joints 1-4) and 12 N m (joints 5-7); velocities 2.175 rad/s
  (joints 1-4) and 2.61 rad/s (joints 5-7).
-->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1"/>
  <link name="panda_link2"/>
  <link name="panda_link3"/>
  <link name="panda_link4"/>
  <link name="panda_link5"/>
  <link name="panda_link6"/>
  <link name="panda_link7"/>
  <link name="panda_link8"/>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>

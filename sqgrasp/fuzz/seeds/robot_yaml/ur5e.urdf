<?xml version="1.0"?>
<!--
  Universal Robots UR5e: kinematic chain only (no meshes, visuals or inertials),
  written for sqgrasp from the public standard Denavit-Hartenberg table
  (Universal Robots' published DH parameters; DESIGN.md section 6), metres and
  radians:

    joint   d          a          alpha
    1       0.1625     0          pi/2
    2       0          -0.425     0
    3       0          -0.3922    0
    4       0.1333     0          pi/2
    5       0.0997     0          -pi/2
    6       0.0996     0          0

  Frame convention. Standard DH gives DH frame i = DH frame i-1 * RotZ(q_i) *
  TransZ(d_i) * TransX(a_i) * RotX(alpha_i): the joint rotation comes first,
  the fixed part of row i after it. A URDF joint is the other way round (fixed
  origin, then the motion), so the fixed part of row i-1 becomes the origin of
  joint i:
    joint 1 origin = identity,
    joint i origin = TransZ(d_(i-1)) * TransX(a_(i-1)) * RotX(alpha_(i-1)),
    flange_joint (fixed) = TransZ(d_6) * TransX(a_6) * RotX(alpha_6),
  each joint rotating about its own z axis. A URDF origin is Trans(xyz) * Rot(rpy),
  so xyz = (a, 0, d) and rpy = (alpha, 0, 0). Hence base_link IS DH frame 0 and
  flange IS DH frame 6, and the chain base_link -> flange has exactly the forward
  kinematics of the DH product. The intermediate links are DH frame i-1 turned by
  q_i (link origins on the joint axes), not DH frames i.

  Limits: +-2 pi on every joint; effort and velocity are the public datasheet
  figures (150 N m on the base, shoulder and elbow, 28 N m on the wrists;
  180 deg/s, about 3.14 rad/s).
-->
<robot name="ur5e">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="flange"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.14"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.14"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>

# sqgrasp robot description: Franka Emika Panda arm (without the hand; the
# hand is a gripper, `--gripper franka`).
# Kinematics from the public modified-DH table (DESIGN.md §6); panda.urdf is
# written from the same table: panda_link0 is DH frame 0 (the mounting
# surface), panda_link1..7 are DH frames 1..7 and panda_link8 is the flange.
name: panda
urdf: panda.urdf
base_link: panda_link0
tip_link: panda_link8
# Pose of the tool frame in the tip frame (where a gripper is mounted); a
# gripper's own TCP offset (the Franka hand: 0.1034 m, -pi/4 about z) is
# added on top of it. Identity: the flange.
tcp_offset: {xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
ik:
  solver: panda  # closed form for a given q7 (He & Liu 2021), q7 swept
  q7_samples: 36
collision:
  margin_m: 0.01
  floor_z_m: 0.0
  # Capsules (end points a, b in the link's frame, metres): coarse
  # approximations of the housings around the kinematic skeleton (link
  # frames at q = 0: 1 and 2 at z 0.333, 3 and 4 at the elbow, z 0.649,
  # 5 and 6 at the wrist, z 1.033, 7 at x 0.088), radii rounded up.
  capsules:
    - {name: base, link: panda_link0, a: [-0.05, 0, 0.03], b: [0, 0, 0.14], radius: 0.09}
    - {name: shoulder, link: panda_link1, a: [0, 0, -0.19], b: [0, 0, 0], radius: 0.07}
    - {name: upper_arm, link: panda_link2, a: [0, 0, 0], b: [0, -0.2, 0], radius: 0.07}
    - {name: elbow_lower, link: panda_link3, a: [0, 0, -0.12], b: [0.0825, 0, 0], radius: 0.065}
    - {name: elbow_upper, link: panda_link4, a: [0, 0, 0], b: [-0.0825, 0.12, 0], radius: 0.065}
    - {name: forearm, link: panda_link5, a: [0, 0, -0.26], b: [0, 0, -0.02], radius: 0.06}
    - {name: wrist, link: panda_link6, a: [0, 0, 0], b: [0.088, 0, 0], radius: 0.06}
    - {name: flange, link: panda_link7, a: [0, 0, 0], b: [0, 0, 0.08], radius: 0.05}

name: panda
urdf: panda.urdf
base_link: panda_link0
tip_link: panda_link8
tcp_offset: {xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
ik:
  solver: kdl
  restarts: 1
collision:
  margin_m: 0.01
  floor_z_m: 0.0
  capsules:
    - {name: base, link: panda_link0, a: [-0.05, 0, 0.03], b: [0, 0, 0.14], radius: 0.09}
    - {name: shoulder, link: panda_link1, a: [0, 0, -0.19], b: [0, 0, 0], radius: 0.07}
    - {name: upper_arm, link: panda_link2, a: [0, 0, 0], b: [0, -0.2, 0], radius: 0.07}
    - {name: elbow_lower, link: panda_link3, a: [0, 0, -0.12], b: [0.0825, 0, 0], radius: 0.065}
    - {name: elbow_upper, link: panda_link4, a: [0, 0, 0], b: [-0.0825, 0.12, 0], radius: 0.065}
    - {name: forearm, link: panda_link5, a: [0, 0, -0.26], b: [0, 0, -0.02], radius: 0.06}
    - {name: wrist, link: panda_link6, a: [0, 0, 0], b: [0.088, 0, 0], radius: 0.06}
    - {name: flange, link: panda_link7, a: [0, 0, 0], b: [0, 0, 0.08], radius: 0.05}

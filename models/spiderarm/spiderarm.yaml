# SpiderArm: the 12-DoF hybrid cable-driven robot (HCDR) of Bhattacharya et al., TCST 2023:
# a spatial cable robot (8 cables over base swivel pulleys, in a 2.28 m cube) carrying an
# approximate UR3. Numbers from CASPR's model data (models/HCDM/SpiderBot_UR3, cable set
# CUcablerobot, op set ee_position), written in drake-cable's own format.
# q = [x, y, z, a, b, g (platform, translation then intrinsic x-y-z Euler); q7..q12 (UR3)].
# The platform mass/COM/inertia and the UR3 inertias are CASPR's placeholders ("guess").
name: spiderarm
description: >-
  SpiderArm: 6-DoF cable-suspended platform (8 cables, swivel pulleys R = 0.045 m) with a
  6-DoF UR3-like arm whose joints are directly actuated.

bodies:
  - name: platform
    mass: 10.0
    com: [0, 0, 0]
    inertia: [1, 1, 1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0, 0.341]]
    joint:
      type: spatial_xyz
      parent: world
      location: [0, 0, 0]
      q_initial: [1.4450, 1.0005, 0.9025, 0, 0, 0]
      q_min: [0, 0, 0, -0.1, -0.1, -0.1]
      q_max: [2.28, 2.28, 2.28, 0.1, 0.1, 0.1]

  - name: shoulder
    mass: 2.0
    com: [0, 0, -0.02]
    inertia: [0.5, 0.1, 0.5, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0.1198, -0.02]]
    joint: {type: revolute_z, parent: platform, location: [0, 0, 0.341], q_initial: [0],
            q_min: [-3.1416], q_max: [3.1416], actuated: true}

  - name: upper_arm
    mass: 3.42
    com: [0.1136, -0.0041, 0]
    inertia: [0.1, 0.5, 0.5, 0, 0, 0]
    segment: [[0, 0, 0], [0.255, -0.0925, 0]]
    joint: {type: revolute_y, parent: shoulder, location: [0, 0.1198, -0.02], q_initial: [0],
            q_min: [-3.1416], q_max: [3.1416], actuated: true}

  - name: forearm
    mass: 1.26
    com: [0.1633, -0.0035, 0]
    inertia: [0.1, 0.5, 0.5, 0, 0, 0]
    segment: [[0, 0, 0], [0.2245, -0.007, 0]]
    joint: {type: revolute_y, parent: upper_arm, location: [0.255, -0.0925, 0], q_initial: [0],
            q_min: [-3.1416], q_max: [3.1416], actuated: true}

  - name: wrist_1
    mass: 0.8
    com: [0, 0.0851, -0.01]
    inertia: [0.1, 0.1, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0.0792, -0.043]]
    joint: {type: revolute_y, parent: forearm, location: [0.2245, -0.007, 0], q_initial: [0],
            q_min: [-3.1416], q_max: [3.1416], actuated: true}

  - name: wrist_2
    mass: 0.8
    com: [0, -0.01, -0.04]
    inertia: [0.1, 0.1, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0.043, -0.0405]]
    joint: {type: revolute_z, parent: wrist_1, location: [0, 0.0792, -0.043],
            q_initial: [-1.5708], q_min: [-3.1416], q_max: [3.1416], actuated: true}

  - name: wrist_3
    mass: 0.35
    com: [0, 0.0163, 0]
    inertia: [0.1, 0.1, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0.0325, 0]]
    joint: {type: revolute_y, parent: wrist_2, location: [0, 0.043, -0.0405], q_initial: [0],
            q_min: [-3.1416], q_max: [3.1416], actuated: true}

# Each cable leaves a swivel pulley at the frame (fixed point F, entry axis = swivel axis,
# radius 0.045 m) and ends at the platform-box corner nearest to it.
cables:
  - name: X
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [0.083, 2.197, 1.905], axis: [0, 0, 1], radius: 0.045}
      - {body: platform, point: [-0.200, 0.160, 0.07]}
  - name: Y
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [2.197, 2.197, 0.095], axis: [0, 0, -1], radius: 0.045}
      - {body: platform, point: [0.200, 0.160, -0.07]}
  - name: Z
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [2.197, 2.197, 1.905], axis: [0, 0, 1], radius: 0.045}
      - {body: platform, point: [0.200, 0.160, 0.07]}
  - name: A
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [2.197, 0.083, 0.095], axis: [0, 0, -1], radius: 0.045}
      - {body: platform, point: [0.200, -0.160, -0.07]}
  - name: B
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [2.197, 0.083, 1.905], axis: [0, 0, 1], radius: 0.045}
      - {body: platform, point: [0.200, -0.160, 0.07]}
  - name: C
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [0.083, 0.083, 0.095], axis: [0, 0, -1], radius: 0.045}
      - {body: platform, point: [-0.200, -0.160, -0.07]}
  - name: U
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [0.083, 0.083, 1.905], axis: [0, 0, 1], radius: 0.045}
      - {body: platform, point: [-0.200, -0.160, 0.07]}
  - name: V
    f_min: 1
    f_max: 500
    route:
      - pulley: {point: [0.083, 2.197, 0.095], axis: [0, 0, -1], radius: 0.045}
      - {body: platform, point: [-0.200, 0.160, -0.07]}

operational_space:
  type: pose              # world position of the point + roll-pitch-yaw of wrist_3
  body: wrist_3
  offset: [0, 0.0325, 0]  # the wrist-3 tip

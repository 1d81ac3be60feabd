# FASTKIT-Planar: the 7-DoF hybrid cable-driven robot (HCDR) of Bhattacharya et al., TCST
# 2023: a planar cable robot between two mobile bases. Numbers from CASPR's model data
# (models/HCDM/FASTKIT_Planar, cable set original, op set ee_position), written in
# drake-cable's own format. The tree branches: base 1 carries base 2 and the platform.
# q = [x1, y1, psi1 (base 1, planar x-y); d (base 2 along base-1 x); xp, zp, thp (platform,
# planar x-z in the base-1 frame)]. All inertias are CASPR's round placeholders.
name: fastkit_planar
description: >-
  FASTKIT-Planar: two mobile bases (2 m posts; base 1 planar x-y-yaw, base 2 prismatic along
  base-1 x, both directly actuated) and a planar x-z platform held by 4 cables, 2 per post.

bodies:
  - name: base_1
    mass: 10
    com: [0, 0, 0.35]
    inertia: [1.0, 1.0, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0, 2]]   # the 2 m post
    joint:
      type: planar_xy
      parent: world
      q_initial: [0, 0, 0]
      q_min: [-10, -10, -3.1416]
      q_max: [10, 10, 3.1416]
      actuated: true

  - name: base_2
    mass: 10
    com: [0, 0, 0.35]
    inertia: [1.0, 1.0, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0, 2]]
    joint:
      type: prismatic_x
      parent: base_1
      q_initial: [3]
      q_min: [2.0]
      q_max: [4.0]
      actuated: true

  - name: platform
    mass: 1
    com: [0, 0, 0]
    inertia: [0.1, 0.1, 0.1, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0, 0]]   # a point
    joint:
      type: planar_xz
      parent: base_1
      q_initial: [1.5, 1.75, 0]
      q_min: [0.5, 0.0, -3.1416]
      q_max: [2.5, 2.0, 3.1416]

cables:
  - name: c1
    f_min: 0
    f_max: 100
    route:
      - {body: base_1, point: [0, 0, 0.75]}
      - {body: platform, point: [-0.0612, 0, -0.0354]}
  - name: c2
    f_min: 0
    f_max: 100
    route:
      - {body: base_1, point: [0, 0, 2.0]}
      - {body: platform, point: [-0.0612, 0, 0.0354]}
  - name: c3
    f_min: 0
    f_max: 100
    route:
      - {body: base_2, point: [0, 0, 0.75]}
      - {body: platform, point: [0.0612, 0, -0.0354]}
  - name: c4
    f_min: 0
    f_max: 100
    route:
      - {body: base_2, point: [0, 0, 2.0]}
      - {body: platform, point: [0.0612, 0, 0.0354]}

operational_space:
  type: position
  body: platform
  offset: [0, 0, 0]
  axes: xyz

# A small test robot: a branching tree whose Drake coordinate order differs from the file's,
# with a multi-segment cable routed through several bodies (two via points on one body) and a
# swivel-pulley cable. Bodies are listed children-first on purpose.
name: branching
bodies:
  - name: arm_a
    mass: 0.5
    com: [0.1, 0, 0]
    inertia: [0.001, 0.004, 0.004, 0.0001, 0, 0]
    segment: [[0, 0, 0], [0.2, 0, 0]]
    joint: {type: spherical_xyz, parent: hub, location: [0.1, 0, 0.1], q_initial: [0.1, -0.2, 0.3]}
  - name: arm_b
    mass: 0.4
    com: [-0.1, 0, 0]
    inertia: [0.001, 0.003, 0.003, 0, 0, 0]
    joint: {type: revolute_y, parent: hub, location: [-0.1, 0, 0.1], q_initial: [0.2],
            actuated: true, effort_min: [-5], effort_max: [5]}
  - name: hub
    mass: 1.0
    com: [0, 0, 0.05]
    inertia: [0.02, 0.02, 0.01, 0, 0, 0]
    segment: [[0, 0, 0], [0, 0, 0.1]]
    joint: {type: revolute_z, parent: world, location: [0, 0, 0.5], q_initial: [0.1],
            q_min: [-1], q_max: [1]}
cables:
  - name: direct
    f_min: 1
    f_max: 50
    route:
      - world: [0.4, 0.3, 1.0]
      - {body: arm_a, point: [0.15, 0.02, 0]}
  - name: routed
    f_min: 0
    f_max: 50
    route:
      - world: [0, 0, 1.2]
      - {body: hub, point: [0.02, 0.03, 0.08]}
      - {body: arm_b, point: [-0.05, 0.01, 0.01]}
      - {body: arm_b, point: [-0.15, -0.01, 0.01]}
      - world: [-0.5, -0.2, 0.2]
  - name: pulley
    f_min: 0
    f_max: 50
    route:
      - pulley: {point: [0.5, -0.5, 1.0], axis: [0, 0, 1], radius: 0.04}
      - {body: arm_a, point: [0.2, -0.02, 0.01]}
  - name: back
    f_min: 0
    f_max: 50
    route:
      - world: [-0.4, 0.3, 0.0]
      - {body: arm_b, point: [-0.2, 0, 0]}
operational_space:
  type: position
  body: arm_a
  offset: [0.2, 0, 0]
  axes: xz

# BMArm: the 4-DoF multilink cable-driven robot (MCDR) of Bhattacharya et al., TCST 2023.
# Numbers from CASPR's model data (models/MCDM/BMArm, cable set WORKING, op set ee_pose),
# written in drake-cable's own format. q = [alpha, beta, gamma (shoulder, intrinsic x-y-z
# Euler angles), theta (elbow about x)]. At q = 0 the arm points along +y; gravity is -z.
name: bmarm
description: >-
  BMArm: 2-link arm, spherical shoulder (xyz Euler) and revolute elbow, driven by 6 cables
  (4 to the upper arm, 2 straight from the base to the forearm across both joints).

bodies:
  - name: upper_arm
    mass: 0.9810187
    com: [6.11879e-5, 0.142722, 9.20007e-5]
    # about the COM, body axes: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (CAD products used as entries)
    inertia: [0.0217208, 2.0494929e-4, 0.0217454, -7.8453915e-6, -1.3062675e-6, -1.1791055e-5]
    segment: [[0, 0, 0], [0, 0.367, 0]]
    joint:
      type: spherical_xyz
      parent: world
      location: [0, 0, 0]
      q_initial: [0.18, 0, 0]
      q_min: [-1, -1, -1]
      q_max: [1, 1, 1]

  - name: lower_arm
    mass: 0.1313765
    com: [1.56661e-7, 0.0801433, -1.28202e-7]
    inertia: [4.9116366e-4, 1.9877175e-5, 4.9029819e-4, 0, 6.5012847e-7, 0]
    segment: [[0, 0, 0], [0, 0.243, 0]]
    joint:
      type: revolute_x
      parent: upper_arm
      location: [0, 0.367, 0]
      q_initial: [-0.45]
      q_min: [-1]
      q_max: [1]

cables:
  - name: c1
    f_min: 10
    f_max: 80
    route:
      - world: [-0.106066, 0.021, -0.106066]
      - {body: upper_arm, point: [-0.0248764, 0.2195, 1.8743851e-4]}
  - name: c2
    f_min: 10
    f_max: 80
    route:
      - world: [-0.106066, 0.021, 0.106066]
      - {body: upper_arm, point: [-0.0248764, 0.2545, 1.8743851e-4]}
  - name: c3
    f_min: 10
    f_max: 80
    route:
      - world: [0.106066, 0.021, -0.106066]
      - {body: upper_arm, point: [0.025124, 0.2195, 1.8743851e-4]}
  - name: c4
    f_min: 10
    f_max: 80
    route:
      - world: [0.106066, 0.021, 0.106066]
      - {body: upper_arm, point: [0.025124, 0.2545, 1.8743851e-4]}
  - name: c5
    f_min: 10
    f_max: 80
    route:
      - world: [0, 0.021, 0.25]
      - {body: lower_arm, point: [7.6133042e-8, 0.0705005, 0.0249999]}
  - name: c6
    f_min: 10
    f_max: 80
    route:
      - world: [0, 0.021, -0.25]
      - {body: lower_arm, point: [7.6133042e-8, 0.0705005, -0.0250003]}

operational_space:
  type: position
  body: lower_arm
  offset: [0, 0.243, 0]   # the forearm tip
  axes: xyz

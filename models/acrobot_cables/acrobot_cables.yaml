# Drake's acrobot (shipped inside the pydrake wheel) driven by four cables: an example of a model
# whose bodies and joints come from a Drake-parsed multibody file, with cables, actuation and
# the operational space written here against the parsed names. Not one of the paper's robots.
# The file's base_link is welded to the world (it becomes a fixed frame of the world); the two
# links hang down (gravity -z) and turn about the world y axis: q = [shoulder, elbow] [rad].
# The file's joint damping (0.1) is not used: joints are ideal, as in every model file.
name: acrobot_cables
description: >-
  Drake's acrobot (package://drake/examples/acrobot/Acrobot.urdf) as a planar cable-driven
  arm: 2 revolute joints about y, 4 cables in the x-z plane (two per link), the hand tracked
  in x and z.

multibody:
  file: package://drake/examples/acrobot/Acrobot.urdf
  joints:
    shoulder: {q_initial: [0.3], q_min: [-1.2], q_max: [1.2]}
    elbow: {q_initial: [-0.4], q_min: [-1.5], q_max: [1.5]}
  segments:                    # link centre lines (link frames), for interference avoidance
    upper_link: [[0, 0, 0], [0, 0, -1]]
    lower_link: [[0, 0, 0], [0, 0, -2.1]]

cables:                        # world anchors in the links' planes (y = 0.15 and y = 0.25)
  - name: upper_left
    f_min: 1
    f_max: 200
    route:
      - world: [-1.5, 0.15, 0.5]
      - {body: upper_link, point: [0, 0, -0.8]}
  - name: upper_right
    f_min: 1
    f_max: 200
    route:
      - world: [1.5, 0.15, 0.5]
      - {body: upper_link, point: [0, 0, -0.8]}
  - name: lower_left
    f_min: 1
    f_max: 200
    route:
      - world: [-2.0, 0.25, -1.0]
      - {body: hand, point: [0, 0, 0.3]}     # a frame of the file: 0.3 m above the hand
  - name: lower_right
    f_min: 1
    f_max: 200
    route:
      - world: [2.0, 0.25, -1.0]
      - {body: hand, point: [0, 0, 0.3]}

operational_space:
  type: position
  body: hand                   # the file's frame "hand" (lower_link, 2.1 m along -z)
  axes: xz

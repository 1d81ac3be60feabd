# Your own trajectory: BMArm follows a figure eight given as a CSV of time and position
# (bmarm_figure_eight.csv: columns t, x, y, z; offsets from the start x0 in world axes, frame
# start; 0.1 s apart, interpolated by a C2 cubic spline at rest at both ends). Add columns
# roll, pitch, yaw for a robot whose operational space has angles. The samples were made as
# x = 0.04 sin(phi), z = 0.025 sin(2 phi), phi = 2 pi s(t/6) with the quintic time scaling s.
# Way points instead of a file:
#   trajectory: {shape: waypoints, points: [[0.04, 0, 0], [0, 0, 0.03], [0, 0, 0]],
#                segment_durations: [2, 2, 2], duration: 6}
# Settings as bmarm_star (Table III row 1); see docs/trajectories.md, "Your own trajectories".
name: bmarm_figure_eight
robot: bmarm
q_initial: [0.18, 0, 0, -0.45]
trajectory:
  shape: csv
  file: bmarm_figure_eight.csv   # relative to this file
  frame: start                   # offsets from x0; `world` for world positions (the first must be x0)
  duration: 6.0                  # the CSV's last time
controller:
  rate_hz: 100
  kp: [200]
  kd: [28]
  manipulability: {enabled: true, k1: 1.0}
theta:
  alpha: 1.0e-6
  beta: 0.0

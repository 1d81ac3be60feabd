# TCST 2023 Table III row 1: BMArm tracks CASPR's star_m (5 s, xz-plane) from
# q = [0.18, 0, 0, -0.45], 100 Hz, Kp = 200 I, Kd = 28 I, alpha = 1e-6, beta = 0 (no avoidance
# in the cost). Expected: success.
name: bmarm_star
robot: bmarm
q_initial: [0.18, 0, 0, -0.45]
trajectory:
  shape: star          # CASPR star_m way points, offsets from x0 in the xz-plane
  duration: 5.0
  plane: xz
controller:
  rate_hz: 100
  kp: [200]
  kd: [28]
  manipulability: {enabled: true, k1: 1.0}
theta:
  alpha: 1.0e-6
  beta: 0.0

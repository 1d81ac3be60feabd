# TCST 2023 Table III row 2: as row 1 (bmarm_star.yaml) but starting with a twist of the
# upper arm, q = [0.18, 0.2, 0, -0.45], still without avoidance (beta = 0).
# The paper reports a failure: K(q) collapses to 0 and the tracking diverges.
name: bmarm_star_twisted
robot: bmarm
q_initial: [0.18, 0.2, 0, -0.45]
trajectory:
  shape: star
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

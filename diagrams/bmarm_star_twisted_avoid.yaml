# TCST 2023 Table III row 3: the twisted start of row 2 with the avoidance function on
# (beta = 1e-2): low-manipulability avoidance (h = K(q), weight 1) combined with joint-limit
# avoidance (sigmoid weight). The paper reports success with K(q) kept up.
# k1, the joint-limit buffer and lambda are not given in the paper (our values).
name: bmarm_star_twisted_avoid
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
  manipulability: {enabled: true, k1: 10.0}   # k1 = 10: K stays above row 2's, tracking unchanged
  joint_limits: {enabled: true, buffer: 0.1, lambda_w: 100.0, k1: 1.0, hard_limit: 0.0, hard_band: 0.02}
theta:
  alpha: 1.0e-6
  beta: 1.0e-2

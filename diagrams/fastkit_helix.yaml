# TCST 2023 Table III row 5: FASTKIT-Planar tracks a spherical helix at 200 Hz with
# Kp = 200 I, Kd = 20 I, alpha = 1e-6, beta = 0.1, from q = [0, 0, 0, 3, 1.5, 1.35, 0]
# (x0 = [1.5, 0, 1.35]; the paper's q0 column is garbled). Avoidance: low manipulability
# plus the platform-to-post distances (the paper's "EE to the closest mobile base").
# The helix's size and duration and the distance buffer are not given (our choice).
name: fastkit_helix
robot: fastkit_planar
q_initial: [0, 0, 0, 3, 1.5, 1.35, 0]
trajectory:
  shape: spherical_helix
  duration: 10.0
  radius: 0.3
  height: 0.3
  turns: 3
  plane: xy          # axis along world z
controller:
  rate_hz: 200
  kp: [200]
  kd: [20]
  manipulability: {enabled: true, k1: 1.0}
  interference:
    enabled: true
    body_pairs: [[platform, base_1], [platform, base_2]]
    buffer: 0.3
    hard_limit: 0.1
    hard_band: 0.02
    lambda_w: 200.0
    k1: 1.0
theta:
  alpha: 1.0e-6
  beta: 0.1

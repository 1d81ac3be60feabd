# TCST 2023 §VII.B (ILC): pattern search on the SpiderArm rose, the paper's settings:
# theta0 = [0 ... 0, ln 1e-6, ln 1e-2], step 1, 15 iterations of 2 x 14 + 1 = 29 rollouts
# (435 in all), rho_E = rho_C = rho_D = 1. The controller is spiderarm_rose.yaml's.
# Normalisation: by the theta0 rollout (the paper's three preliminary runs are available as
# `normalization: separate`, at 4x the rollouts). Bounds (not given): d in [-5, 5],
# ln alpha in [ln 1e-9, ln 1e2], ln beta in [ln 1e-6, ln 10].
name: spiderarm_rose_ilc
robot: spiderarm
trajectory:
  shape: rose
  duration: 20.0
  amplitude: 0.45
  petals: 2
  plane: yz
controller:
  rate_hz: 100
  kp: [40, 40, 40, 5, 5, 5]
  kd: [12.6, 12.6, 12.6, 4.5, 4.5, 4.5]
  manipulability: {enabled: true, k1: 1.0}
  interference:
    enabled: true
    cable_bodies: [shoulder, upper_arm, forearm, wrist_1, wrist_2, wrist_3]
    buffer: 0.2
    hard_limit: 0.1
    hard_band: 0.02
    lambda_w: 200.0
    k1: 1.0
theta:
  alpha: 1.0e-6
  beta: 1.0e-2
ilc:
  optimizer: pattern_search
  pattern_search: {step: 1.0, iterations: 15, rho: 1.0, step_tolerance: 1.0e-2}
  performance: {rho_e: 1.0, rho_c: 1.0, rho_d: 1.0, normalization: baseline}

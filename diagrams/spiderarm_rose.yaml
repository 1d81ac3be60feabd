# TCST 2023 Table III row 4: SpiderArm tracks a rose (T = 20 s, amplitude 0.45 m) at 100 Hz
# with low-manipulability and cable-link interference avoidance over the 48 pairs of the
# 8 cables and the 6 UR3 links (buffer 0.2 m, hard limit 0.1 m).
# Gains: position Kp 40 I, Kd 12.6 I; orientation Kp 5 I, Kd 4.5 I; alpha 1e-6, beta 0.2.
# Start: CASPR's q_initial, which puts the tip at x0 = [2, 1.1, 1.14] with orientation
# Rz(-pi/2) (the paper's "[0, 0, -pi/2]"). The rose's plane (y-z at x = 2.0) and petal count
# are our choice; the orientation is held at its start value.
name: spiderarm_rose
robot: spiderarm
trajectory:
  shape: rose
  duration: 20.0
  amplitude: 0.45
  petals: 2          # rose r = A sin(2 phi): 4 petals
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
  beta: 0.2

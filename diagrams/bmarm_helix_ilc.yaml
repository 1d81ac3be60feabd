# TCST 2023 §VIII.B (hardware ILC), run in simulation: BMArm tracks a helix (radius 0.06 m,
# thickness 0.012 m, axis along y, i.e. "rotated about y") from q = [0.08, 0, 0, -0.2] with
# the hardware gains Kp = 20000 I, Kd = 282 I, alpha = 1e-6, beta = 1, 200 Hz; particle swarm
# with 6 particles x 15 iterations (90 rollouts), omega = 0.73, phi_p = phi_g = 1.5 and the
# paper's bounds theta in [-2,-2,-2,-2, ln 1e-7, ln 0.1] .. [2,2,2,2, ln 1e-5, ln 10].
# The helix's duration and turns are not given (ours: 10 s, 3 turns). The helix starts at the
# robot's x0, so its centre is x0 + (0, 0.006, 0) rather than the paper's (0, 0.595, 0).
name: bmarm_helix_ilc
robot: bmarm
q_initial: [0.08, 0, 0, -0.2]
trajectory:
  shape: spherical_helix
  duration: 10.0
  radius: 0.06
  height: 0.012
  turns: 3
  plane: xz          # axis n = x × z = -y
controller:
  rate_hz: 200
  kp: [20000]
  kd: [282]
  manipulability: {enabled: true, k1: 10.0}
  joint_limits: {enabled: true, buffer: 0.1, lambda_w: 100.0, k1: 1.0}
theta:
  alpha: 1.0e-6
  beta: 1.0
ilc:
  optimizer: particle_swarm
  lower: [-2, -2, -2, -2, -16.11809565, -2.30258509]
  upper: [2, 2, 2, 2, -11.51292546, 2.30258509]
  particle_swarm: {particles: 6, iterations: 15, inertia: 0.73, phi_p: 1.5, phi_g: 1.5, seed: 0}
  performance: {rho_e: 1.0, rho_c: 1.0, normalization: baseline}

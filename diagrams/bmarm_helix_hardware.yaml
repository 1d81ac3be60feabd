# TCST 2023 §VIII (hardware results), against an arm: BMArm tracks the helix of
# bmarm_helix_ilc.yaml (radius 0.06 m, thickness 0.012 m, 3 turns, axis along y) from
# q = [0.08, 0, 0, -0.2] with the hardware gains Kp = 20000 I, Kd = 282 I, alpha = 1e-6,
# beta = 1 at 200 Hz. The controller's a* becomes cable-length commands s1(q_{k+1}) by a
# one-period forward-dynamics step; encoder lengths come back and forward kinematics gives
# (q, q'). See docs/hardware_mode.md.
#
# `drake-cable run bmarm_helix_hardware --emulate` plays the arm with the emulator in a child
# process over a pseudo-terminal (add --lockstep for the same numbers on any machine). For a
# real arm set hardware.lcm.lcm_url to the lab's URL (e.g. udpm://239.255.76.67:7667?ttl=0) or
# use `--serial-port /dev/ttyUSB0`; the default memq:// only reaches an arm in the same process.
name: bmarm_helix_hardware
robot: bmarm
mode: hardware
q_initial: [0.08, 0, 0, -0.2]
trajectory:
  shape: spherical_helix
  # 20 s (the paper gives no duration). At 10 s the fastest turn is marginal when the emulator
  # shares this Python process (--emulate): GIL latency spikes of ~10 ms let the stiff loop
  # (Kp = 20000) reach the 200 N winch tension limit in some runs; in its own process
  # (drake-cable emulate ... --transport serial) the 10 s helix tracks within 13 mm.
  duration: 20.0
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
simulation:
  max_tracking_error: 0.05
hardware:
  transport: lcm
  lcm: {lcm_url: "memq://"}
  watchdog_periods: 10
  max_length_rate: 0.5
  receive_lead: 0.0005
  send_delay: 0.0005
  forward_dynamics_substeps: 1
  emulator:
    status_rate_hz: 1000
    winch_time_constant: 0.001
    cable_stiffness: 20000
    cable_damping: 100
    tension_limit: 200
    length_resolution: 1.0e-5

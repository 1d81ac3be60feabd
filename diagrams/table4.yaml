# TCST 2023 Table IV: nine robot-trajectory cases with noisy cable-length feedback, before
# and after ILC. `drake-cable study diagrams/table4.yaml --out DIR [--quick]`.
#
# Per robot the controller is that of Table III (BMArm row 3 from the untwisted start, beta
# 1e-2; SpiderArm row 4 with the ILC's beta = 1e-2; FASTKIT row 5). The paper gives no
# formula, size or duration for most trajectories: ours are written down in
# docs/trajectories.md and here; all start at the robot's x0. The paper's values are copied
# from its Table IV (its "Net" time is undefined there).
name: table4
feedback: {mode: measured, length_noise: 1.0e-4, seed: 0}
ilc_iterations: 5
normalization: running_min
quick_duration: 0.5
quick_iterations: 1
cases:
  - name: bmarm_star
    robot_label: BMArm
    trajectory_label: Star
    scenario: bmarm_star_twisted_avoid
    q_initial: [0.18, 0, 0, -0.45]
    trajectory: {shape: star, duration: 5.0, plane: xz}
    paper: {rmse_before: [9.87e-3, 4.58e-4, 1.16e-2], rmse_after: [9.64e-3, 4.49e-4, 1.16e-2],
            force_before: 45.6, force_after: 45.0, controller_s: 0.012, net_s: 1.38}
  - name: bmarm_toroidal
    robot_label: BMArm
    trajectory_label: Toroidal
    scenario: bmarm_star_twisted_avoid
    q_initial: [0.18, 0, 0, -0.45]
    trajectory: {shape: toroidal, duration: 10.0, plane: xz, major_radius: 0.03, minor_radius: 0.008, windings: 6}
    paper: {rmse_before: [1.16e-3, 1.85e-4, 1.20e-3], rmse_after: [7.77e-4, 1.68e-4, 1.20e-3],
            force_before: 45.6, force_after: 44.8, controller_s: 0.012, net_s: 3.53}
  - name: bmarm_spherical_helix
    robot_label: BMArm
    trajectory_label: Spherical helix
    scenario: bmarm_star_twisted_avoid
    q_initial: [0.18, 0, 0, -0.45]
    trajectory: {shape: spherical_helix, duration: 10.0, plane: xz, radius: 0.06, height: 0.012, turns: 3}
    paper: {rmse_before: [4.30e-3, 3.20e-4, 5.12e-3], rmse_after: [4.58e-3, 3.15e-4, 5.08e-3],
            force_before: 43.5, force_after: 43.4, controller_s: 0.012, net_s: 3.37}
  - name: spiderarm_rose
    robot_label: SpiderArm
    trajectory_label: Rose
    scenario: spiderarm_rose
    beta: 1.0e-2
    trajectory: {shape: rose, duration: 20.0, amplitude: 0.45, petals: 2, plane: yz}
    paper: {rmse_before: [3.57e-3, 1.41e-2, 9.03e-3], rmse_after: [5.05e-4, 1.92e-3, 1.96e-3],
            force_before: 263, force_after: 208, direct_before: 18.4, direct_after: 18.8,
            controller_s: 0.014, net_s: 5.83}
  - name: spiderarm_cylinder_sine
    robot_label: SpiderArm
    trajectory_label: Cylinder sine wave
    scenario: spiderarm_rose
    beta: 1.0e-2
    trajectory: {shape: cylinder_sine, duration: 20.0, plane: yz, radius: 0.3, height: 0.05, waves: 4}
    paper: {rmse_before: [1.90e-3, 7.25e-3, 2.05e-3], rmse_after: [1.94e-3, 7.73e-3, 2.08e-3],
            force_before: 265, force_after: 192, direct_before: 18.6, direct_after: 15.4,
            controller_s: 0.006, net_s: 6.64}
  - name: spiderarm_spherical_helix
    robot_label: SpiderArm
    trajectory_label: Spherical helix
    scenario: spiderarm_rose
    beta: 1.0e-2
    trajectory: {shape: spherical_helix, duration: 20.0, plane: zy, radius: 0.25, height: 0.3, turns: 3}
    paper: {rmse_before: [5.26e-3, 5.41e-3, 5.96e-3], rmse_after: [0.80e-3, 5.32e-3, 0.93e-3],
            force_before: 183, force_after: 152, direct_before: 19.2, direct_after: 19.4,
            controller_s: 0.006, net_s: 2.29}
  - name: fastkit_star
    robot_label: FASTKIT
    trajectory_label: Star
    scenario: fastkit_helix
    # CASPR's FASTKIT star (x, y) way points as offsets from x0 = (1.5, 0, 1.35), 2.5 s each
    trajectory: {shape: star, duration: 12.5, plane: xy,
                 vertices: [[0, 0], [-2.42, -1.77], [-1.5, 1.08], [-0.58, -1.77], [-3.0, 0], [0, 0]],
                 segment_durations: [2.5, 2.5, 2.5, 2.5, 2.5]}
    paper: {rmse_before: [3.40e-2, 2.94e-2, 4.59e-2], rmse_after: [2.85e-2, 1.36e-2, 4.59e-2],
            force_before: 23.5, force_after: 21.6, direct_before: 126, direct_after: 91,
            controller_s: 0.006, net_s: 2.29}
  - name: fastkit_cylinder_sine
    robot_label: FASTKIT
    trajectory_label: Cylinder sine wave
    scenario: fastkit_helix
    trajectory: {shape: cylinder_sine, duration: 20.0, plane: xy, radius: 0.5, height: 0.1, waves: 4}
    paper: {fail_before_time: 10, rmse_after: [6.75e-2, 4.44e-2, 5.17e-2], force_after: 37.7,
            direct_after: 43.8, controller_s: 0.007, net_s: 6.64}
  - name: fastkit_rectangular
    robot_label: FASTKIT
    trajectory_label: Rectangular
    scenario: fastkit_helix
    trajectory: {shape: rectangular, duration: 12.0, plane: xy, width: 1.0, height: 1.0}
    paper: {fail_before_time: 5, rmse_after: [6.68e-3, 2.80e-3, 3.99e-2], force_after: 46.1,
            direct_after: 54.5, controller_s: 0.006, net_s: 2.29}

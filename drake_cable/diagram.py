"""Build the diagram of a scenario: trajectory source → reactive controller → cables → plant,
with the plant's state fed back (true state), plus per-tick loggers.

In hardware mode (``scenario.mode == "hardware"``) the plant and the cables are replaced by a
:class:`~drake_cable.systems.hardware.HardwareInterface` talking to the arm (see
:func:`drake_cable.hardware.station.build_hardware_diagram` and docs/hardware_mode.md).

``build_diagram(scenario)`` returns a :class:`CableRobotDiagram` that holds the systems, a
:class:`~pydrake.systems.analysis.Simulator` configured as the scenario says, and a saved
initial context, so that many runs (ILC rollouts) reuse one diagram: reset with
:meth:`CableRobotDiagram.reset`, set θ, advance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from drake_cable import trajectories as tr
from drake_cable.errors import ScenarioError, TrajectoryError
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.statics import minimum_norm_actuation
from drake_cable.scenario import Scenario, TrajectoryConfig
from drake_cable.systems.controller import ReactiveController
from drake_cable.systems.robot_plant import add_cable_robot


def _kwargs(config: TrajectoryConfig, names: tuple[str, ...]) -> dict:
    return {k: getattr(config, k) for k in names if getattr(config, k) is not None}


def make_trajectory(config: TrajectoryConfig, robot: CableRobot, q0: np.ndarray) -> tr.Trajectory:
    """The reference trajectory of a scenario, starting at x0 = s2(q0)."""
    start = robot.operational_point(q0)
    shape = config.shape
    plane = {} if config.plane is None else {"plane": config.plane}
    T = config.duration
    try:
        if shape == "star":
            position = tr.star_trajectory(
                start,
                vertices=config.vertices,
                segment_durations=config.segment_durations,
                scale=config.scale,
                **plane,
            )
        elif shape == "rectangular":
            position = tr.rectangular_trajectory(start, config.width, config.height, T, **plane)
        elif shape == "waypoints":
            if not config.points or not config.segment_durations:
                raise TrajectoryError("waypoints need 'points' (offsets from x0) and 'segment_durations'")
            points = start + np.vstack([np.zeros(3), np.asarray(config.points, dtype=float)])
            position = tr.QuinticWaypoints(points, config.segment_durations)
        elif shape == "hold":
            position = tr.Hold(start, T)
        else:
            path = {
                "rose": lambda: tr.Rose(**_kwargs(config, ("amplitude", "petals")), **plane),
                "cylinder_sine": lambda: tr.CylinderSineWave(
                    **_kwargs(config, ("radius", "height", "waves")), **plane
                ),
                "spherical_helix": lambda: tr.SphericalHelix(
                    **_kwargs(config, ("radius", "height", "turns")), **plane
                ),
                "toroidal": lambda: tr.Toroidal(
                    **_kwargs(config, ("major_radius", "minor_radius", "windings")), **plane
                ),
            }[shape]()
            position = tr.PathTrajectory(path, start, T)
        space, orientation = robot.operational_space, None
        if space.has_orientation:
            terms = robot.tick_terms(q0, np.zeros(robot.n), link_segments=False)
            o = config.orientation
            orientation = tr.OrientationPath(terms.R, o.axis, o.amplitude, o.cycles)
        starts = robot.operational_points(q0)
        return tr.operational_trajectory(
            position, starts, space.point_rows, orientation, space.orientation_axes
        )
    except (TrajectoryError, TypeError) as exc:
        raise ScenarioError(f"trajectory ({shape}): {exc}") from None


@dataclass
class CableRobotDiagram:
    """A built scenario: systems, simulator and the initial context to reset to.

    Attributes:
        scenario, robot (the controller's model), trajectory, q0 (model order).
        diagram, plant, controller, source: the systems.
        simulator: configured per ``scenario.simulation``.
        loggers: per-tick ``VectorLogSink``s: ``reference``, ``state`` (plant, Drake order),
            ``estimate`` (what the controller saw, model order), ``actuation``, ``diagnostics``.
        hardware: hardware mode only: the :class:`~drake_cable.systems.hardware.HardwareInterface`
            (then ``plant`` is None and ``state`` logs the estimate, model order).
    """

    scenario: Scenario
    robot: CableRobot
    trajectory: tr.Trajectory
    q0: np.ndarray
    diagram: object
    plant: object
    controller: ReactiveController
    source: object
    simulator: Simulator
    loggers: dict
    initial_context: object
    estimator: object = None
    hardware: object = None

    @property
    def period(self) -> float:
        return self.controller.period

    def close(self) -> None:
        """Release what the diagram holds outside of Drake (hardware mode: the link to the arm)."""
        if self.hardware is not None:
            self.hardware.close()

    def reset(self, theta: np.ndarray | None = None) -> None:
        """Restore the initial state (time 0, q0 at rest), set θ, clear the logs."""
        context = self.simulator.get_mutable_context()
        context.SetTimeStateAndParametersFrom(self.initial_context)
        if theta is not None:
            self.controller.set_theta(self.controller.GetMyMutableContextFromRoot(context), theta)
        for logger in self.loggers.values():
            logger.FindMutableLog(context).Clear()
        self.simulator.Initialize()


def _check_q0(scenario: Scenario, robot: CableRobot) -> np.ndarray:
    if scenario.q_initial is None:
        return robot.q_initial.copy()
    q0 = np.asarray(scenario.q_initial, dtype=float)
    if q0.shape != (robot.n,) or not np.all(np.isfinite(q0)):
        raise ScenarioError(
            f"{scenario.source or scenario.name}: q_initial: expected {robot.n} finite values for {robot.name}, got {scenario.q_initial}"
        )
    return q0


def _add_estimator(builder, scenario, robot, q0, period):
    """The forward-kinematics estimator (inputs ``lengths``, ``encoders``), shared by the measured
    feedback of simulation mode and by hardware mode."""
    from drake_cable.systems.estimator import ForwardKinematicsEstimator

    fb = scenario.feedback
    try:
        estimator = ForwardKinematicsEstimator(
            robot,
            period,
            q_initial=q0,
            velocity_filter_tau=fb.velocity_filter_tau,
            max_iterations=fb.fk_max_iterations,
        )
    except ValueError as exc:
        raise ScenarioError(f"{scenario.source or scenario.name}: feedback: {exc}") from None
    builder.AddSystem(estimator)
    estimator.set_name("estimator")
    return estimator


def _add_measured_feedback(builder, scenario, robot, plant, q0, period):
    """Plant state → cable-length sensor (+ joint encoders) → forward-kinematics estimator."""
    from drake_cable.systems.sensors import CableLengthSensor, JointEncoders

    fb = scenario.feedback
    sensor = builder.AddSystem(CableLengthSensor(robot, sigma=fb.length_noise, seed=fb.seed, period=period))
    sensor.set_name("cable_length_sensor")
    estimator = _add_estimator(builder, scenario, robot, q0, period)
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
    builder.Connect(sensor.GetOutputPort("lengths"), estimator.GetInputPort("lengths"))
    if len(estimator.fk.known):
        encoders = builder.AddSystem(
            JointEncoders(
                robot,
                sigma=fb.encoder_noise,
                seed=fb.seed + 1,
                period=period,
                resolution=fb.encoder_resolution,
                coordinates=estimator.fk.known,
            )
        )
        encoders.set_name("joint_encoders")
        builder.Connect(plant.get_state_output_port(), encoders.GetInputPort("plant_state"))
        builder.Connect(encoders.GetOutputPort("encoders"), estimator.GetInputPort("encoders"))
    return estimator


def _add_controller(builder, scenario: Scenario, robot: CableRobot, q0: np.ndarray, trajectory):
    """The reactive controller (warmed up by one tick at q0) and the reference source."""
    a0 = minimum_norm_actuation(robot, q0)
    try:
        controller = ReactiveController(robot, scenario.controller, scenario.theta0(robot.n), a0)
    except ValueError as exc:
        raise ScenarioError(f"{scenario.source or scenario.name}: controller: {exc}") from None
    controller.set_name("controller")
    # One tick at q0 before the run so that compiled kernels are loaded outside of the timings.
    controller.law.step(
        q0, np.zeros(robot.n), np.concatenate([*trajectory.evaluate(0.0)]), scenario.theta0(robot.n)
    )
    builder.AddSystem(controller)
    source = builder.AddSystem(tr.TrajectorySource(trajectory))
    source.set_name("reference")
    return controller, source


def build_diagram(scenario: Scenario, *, transport=None, lcm=None, clock=None) -> CableRobotDiagram:
    """Build the diagram of ``scenario`` (see the module docstring).

    Hardware mode only: ``transport`` (the controller side of a link, e.g. to an emulated arm)
    or ``lcm`` (a ``DrakeLcm`` to share, e.g. one ``memq://`` object) replaces the link that
    ``scenario.hardware`` describes; ``clock`` is an emulated arm's lock-step clock.
    """
    if scenario.mode == "hardware":
        from drake_cable.hardware.station import build_hardware_diagram

        return build_hardware_diagram(scenario, transport=transport, lcm=lcm, clock=clock)
    if scenario.mode != "simulation":
        raise ScenarioError(f"{scenario.name}: mode {scenario.mode!r} is not supported by build_diagram")
    if transport is not None or lcm is not None or clock is not None:
        raise ScenarioError(f"{scenario.name}: a transport or an LCM object is only used in mode hardware")
    robot = load_robot(scenario.robot_path())
    q0 = _check_q0(scenario, robot)
    trajectory = make_trajectory(scenario.trajectory, robot, q0)
    sim = scenario.simulation
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, time_step=sim.plant_time_step, force_mode=sim.force_mode)
    plant = systems.plant
    controller, source = _add_controller(builder, scenario, robot, q0, trajectory)
    period = controller.period
    estimator = None
    estimate_is_state = False  # the controller is fed the plant's state port itself
    if scenario.feedback.mode == "measured":
        estimator = _add_measured_feedback(builder, scenario, robot, plant, q0, period)
        estimate_port = estimator.GetOutputPort("state_estimate")
    elif robot.info.identity:  # true state, already in the model's order
        estimate_port = plant.get_state_output_port()
        estimate_is_state = True
    else:  # true state, mapped from Drake's coordinate order to the model's
        n = robot.n
        P = np.zeros((2 * n, 2 * n))
        P[np.arange(n), robot.info.q_index] = 1.0
        P[n + np.arange(n), n + robot.info.v_index] = 1.0
        to_model = builder.AddSystem(MatrixGain(P))
        to_model.set_name("state_to_model_order")
        builder.Connect(plant.get_state_output_port(), to_model.get_input_port())
        estimate_port = to_model.get_output_port()
    builder.Connect(estimate_port, controller.GetInputPort("state_estimate"))
    builder.Connect(source.get_output_port(), controller.GetInputPort("reference"))
    builder.Connect(controller.GetOutputPort("actuation"), systems.actuation.GetInputPort("actuation"))
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, period)
    loggers = {
        "reference": LogVectorOutput(source.get_output_port(), builder, period),
        "state": state_log,
        "estimate": state_log if estimate_is_state else LogVectorOutput(estimate_port, builder, period),
        "actuation": LogVectorOutput(controller.GetOutputPort("actuation"), builder, period),
        "diagnostics": LogVectorOutput(controller.GetOutputPort("diagnostics"), builder, period),
    }
    if estimator is not None:
        loggers["estimator"] = LogVectorOutput(estimator.GetOutputPort("diagnostics"), builder, period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if sim.plant_time_step == 0.0:
        ApplySimulatorConfig(
            SimulatorConfig(
                integration_scheme=sim.integration_scheme,
                max_step_size=sim.max_step_size,
                use_error_control=False,
            ),
            simulator,
        )
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, robot.info.to_drake_q(q0))
    plant.SetVelocities(plant_context, np.zeros(plant.num_velocities()))
    initial = context.Clone()
    built = CableRobotDiagram(
        scenario,
        robot,
        trajectory,
        q0,
        diagram,
        plant,
        controller,
        source,
        simulator,
        loggers,
        initial,
        estimator,
    )
    built.reset()
    return built

"""The closed loop around a station: trajectory source → reactive controller → station, the
station's measurements fed back (the simulated true state, or cable lengths and encoders through
the forward-kinematics estimator), plus per-tick loggers.

Before anything is simulated the start pose is checked (simulation mode, :func:`preflight`):
if no actuation within its bounds (f_min ≤ f ≤ f_max, the joint efforts' limits) holds q0 at
rest, the diagram records the named failure ``infeasible start pose`` and the run loop reports it
as the run's outcome without a tick.

The reference is sampled at the control ticks when the diagram is built (a C++ source, no
Python per tick), so a diagram runs its scenario's duration as it was then: a longer run needs
a new diagram.

``build_closed_loop(scenario)`` returns a :class:`CableRobotDiagram` that holds the systems, a
:class:`~pydrake.systems.analysis.Simulator` configured as the scenario says, and a saved initial
context, so that many runs (ILC rollouts) reuse one diagram: reset with
:meth:`CableRobotDiagram.reset`, set θ, advance (:func:`drake_cable.run_loop.simulate`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_cable.config.scenario import Scenario
from drake_cable.errors import ModelError, ScenarioError
from drake_cable.files.text import describe
from drake_cable.model.model_library import resolve_model_path
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.statics import minimum_norm_actuation, static_imbalance
from drake_cable.station import Station, make_station
from drake_cable.systems.controller import ReactiveController
from drake_cable.systems.estimator import ForwardKinematicsEstimator
from drake_cable.systems.reference_source import sampled_reference
from drake_cable.trajectories import Trajectory, make_trajectory

__all__ = ["INFEASIBLE_START", "CableRobotDiagram", "build_closed_loop", "initial_configuration", "preflight"]

#: The name that starts the failure reason of a run whose start pose cannot be held.
INFEASIBLE_START = "infeasible start pose"


@dataclass
class CableRobotDiagram:
    """A built scenario: systems, simulator and the initial context to reset to.

    Attributes:
        scenario, robot (the controller's model), trajectory, q0 (model order).
        diagram: the closed loop; station, controller, source, estimator (None with true-state
            feedback): its systems.
        simulator: configured per ``scenario.simulation`` (simulation) or paced by the wall clock
            (hardware; not paced in lock-step).
        loggers: per-tick ``VectorLogSink``s: ``reference``, ``state`` (simulation: the plant,
            Drake order; hardware: the estimate, model order), ``estimate`` (what the controller
            saw, model order), ``actuation``, ``diagnostics``, and ``estimator`` with an estimator;
            hardware adds ``hardware_status``, ``measured_lengths``, ``measured_tensions``,
            ``commanded_lengths``.
        preflight_failure: the reason the run cannot start (see :func:`preflight`), or None.
        reference_ticks: the ticks the reference source was sampled for (0 … this,
            :func:`~drake_cable.systems.reference_source.sampled_reference`): the run's length
            when the diagram was built.
    """

    scenario: Scenario
    robot: CableRobot
    trajectory: Trajectory
    q0: np.ndarray
    diagram: object
    station: Station
    controller: ReactiveController
    source: object
    simulator: Simulator
    loggers: dict
    initial_context: object
    reference_ticks: int
    estimator: ForwardKinematicsEstimator | None = None
    preflight_failure: str | None = None

    @property
    def period(self) -> float:
        return self.controller.period

    @property
    def plant(self):
        """The simulated plant (None for a hardware station)."""
        return self.station.plant

    @property
    def hardware(self):
        """The hardware interface (None for a simulated station)."""
        return self.station.hardware

    def close(self) -> None:
        """Release what the diagram holds outside of Drake (hardware mode: the link to the arm)."""
        self.station.close()

    def reset(self, theta: np.ndarray | None = None) -> None:
        """Restore the initial state (time 0, q0 at rest), set θ, clear the logs."""
        context = self.simulator.get_mutable_context()
        context.SetTimeStateAndParametersFrom(self.initial_context)
        if theta is not None:
            self.controller.set_theta(self.controller.GetMyMutableContextFromRoot(context), theta)
        for logger in self.loggers.values():
            logger.FindMutableLog(context).Clear()
        self.simulator.Initialize()


def initial_configuration(scenario: Scenario, robot: CableRobot) -> np.ndarray:
    """q0 (model order): the scenario's ``q_initial``, else the model's; checked against n."""
    if scenario.q_initial is None:
        return robot.q_initial.copy()
    q0 = np.asarray(scenario.q_initial, dtype=float)
    if q0.shape != (robot.n,) or not np.all(np.isfinite(q0)):
        raise ScenarioError(
            f"{scenario.source or scenario.name}: q_initial: expected {robot.n} finite values for {robot.name}, got {describe(scenario.q_initial)}"
        )
    problem = robot.geometry_problem(q0)
    if problem is not None:
        raise ScenarioError(
            f"{scenario.source or scenario.name}: q_initial: the cable geometry is undefined there ({problem})"
        )
    return q0


def _model_file(scenario: Scenario) -> Path:
    """The model file the scenario's ``robot`` names; a name or path that finds no file is the
    scenario's error (``FILE: robot: ...``), a fault inside the model file the model's."""
    where = scenario.source or scenario.name
    try:
        path = resolve_model_path(scenario.robot_path())
    except ModelError as exc:
        raise ScenarioError.at(where, "robot", f"{describe(scenario.robot)}: {exc.reason}") from None
    if not path.is_file():
        raise ScenarioError.at(where, "robot", f"no such model file {describe(str(path))}")
    return path


def preflight(robot: CableRobot, q0: np.ndarray, a0: np.ndarray | None) -> str | None:
    """The reason a simulated run cannot start, or None: ``a0`` is the minimum-norm static
    actuation at q0 (:func:`~drake_cable.model.statics.minimum_norm_actuation`), None when no
    a_min ≤ a ≤ a_max gives B(q0) a = G(q0), the static equilibrium at rest."""
    if a0 is not None:
        return None
    cables = f"{robot.m} cables within [f_min, f_max]" if robot.m else "no cables"
    motors = f" and {robot.p} joint efforts within their limits" if robot.p else ""
    return (
        f"{INFEASIBLE_START}: no actuation ({cables}{motors}) holds q_initial = "
        f"{np.round(q0, 6).tolist()} at rest (static equilibrium B(q) a = G(q)); the best bounded "
        f"actuation leaves {static_imbalance(robot, q0):.3g} N (N·m) unbalanced. Choose another "
        "q_initial (e.g. with `drake-cable describe ROBOT --q ...`) or widen the bounds"
    )


def _controller(builder, scenario: Scenario, robot: CableRobot, q0: np.ndarray, trajectory, a0):
    """The reactive controller (warmed up by one tick at q0), the reference source and the ticks
    it was sampled for."""
    try:
        controller = ReactiveController(robot, scenario.controller, scenario.theta0(robot.n), a0, q0)
    except ValueError as exc:
        raise ScenarioError(f"{scenario.source or scenario.name}: controller.{exc}") from None
    controller.set_name("controller")
    # One tick at q0 before the run so that compiled kernels are loaded outside of the timings.
    controller.law.step(
        q0, np.zeros(robot.n), np.concatenate([*trajectory.evaluate(0.0)]), scenario.theta0(robot.n)
    )
    builder.AddSystem(controller)
    ticks = reference_ticks(scenario, controller.period)
    source = builder.AddSystem(sampled_reference(trajectory, controller.period, ticks))
    source.set_name("reference")
    return controller, source, ticks


def reference_ticks(scenario: Scenario, period: float) -> int:
    """The control ticks of a whole run of ``scenario`` (the reference is sampled at 0 … this)."""
    return max(1, int(round(scenario.run_duration() / period)))


def _estimator(builder, scenario: Scenario, robot: CableRobot, q0: np.ndarray, period: float):
    """The forward-kinematics estimator (inputs ``lengths``, ``encoders``)."""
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
        raise ScenarioError(f"{scenario.source or scenario.name}: feedback.{exc}") from None
    builder.AddSystem(estimator)
    estimator.set_name("estimator")
    return estimator


def build_closed_loop(scenario: Scenario, *, transport=None, lcm=None, clock=None) -> CableRobotDiagram:
    """Build the closed loop of ``scenario`` around its station (see the module docstring).

    Hardware mode only: ``transport``, ``lcm``, ``clock`` as for
    :func:`~drake_cable.station.make_station` (the link to an emulated arm, its lock-step clock).
    """
    scenario.check()  # settings changed in Python since loading (e.g. --duration) are checked too
    robot = load_robot(_model_file(scenario))
    try:  # the ILC box's size depends on the robot: a scenario is whole for its robot or refused
        scenario.ilc.bounds(robot.n)
    except ScenarioError as exc:
        raise ScenarioError(f"{scenario.source or scenario.name}: {exc}") from None
    q0 = initial_configuration(scenario, robot)
    base_dir = Path(scenario.source).parent if scenario.source else None
    trajectory = make_trajectory(scenario.trajectory, robot, q0, base_dir)
    a0 = minimum_norm_actuation(robot, q0)
    builder = DiagramBuilder()
    controller, source, ticks = _controller(builder, scenario, robot, q0, trajectory, a0)
    period = controller.period
    station = make_station(scenario, robot, q0, transport=transport, lcm=lcm, clock=clock)
    builder.AddSystem(station.diagram)
    hardware = station.kind == "hardware"
    estimator = None
    if hardware or scenario.feedback.mode == "measured":
        estimator = _estimator(builder, scenario, robot, q0, period)
        builder.Connect(station.diagram.GetOutputPort("lengths"), estimator.GetInputPort("lengths"))
        if len(estimator.fk.known):
            builder.Connect(station.diagram.GetOutputPort("encoders"), estimator.GetInputPort("encoders"))
        estimate_port = estimator.GetOutputPort("state_estimate")
    else:
        estimate_port = station.diagram.GetOutputPort("state")
    builder.Connect(estimate_port, controller.GetInputPort("state_estimate"))
    builder.Connect(source.get_output_port(), controller.GetInputPort("reference"))
    builder.Connect(controller.GetOutputPort("actuation"), station.diagram.GetInputPort("actuation"))
    if hardware:
        builder.Connect(estimate_port, station.diagram.GetInputPort("state_estimate"))
    loggers = {"reference": LogVectorOutput(source.get_output_port(), builder, period)}
    if hardware:  # no plant: the state is the estimate
        loggers["state"] = loggers["estimate"] = LogVectorOutput(estimate_port, builder, period)
    else:
        loggers["state"] = LogVectorOutput(station.diagram.GetOutputPort("plant_state"), builder, period)
        same = estimator is None and robot.info.identity  # the controller reads the plant's state itself
        loggers["estimate"] = loggers["state"] if same else LogVectorOutput(estimate_port, builder, period)
    loggers["actuation"] = LogVectorOutput(controller.GetOutputPort("actuation"), builder, period)
    loggers["diagnostics"] = LogVectorOutput(controller.GetOutputPort("diagnostics"), builder, period)
    if estimator is not None:
        loggers["estimator"] = LogVectorOutput(estimator.GetOutputPort("diagnostics"), builder, period)
    if hardware:
        for key, port in (
            ("hardware_status", "status"),
            ("measured_lengths", "lengths"),
            ("measured_tensions", "tensions"),
            ("commanded_lengths", "commanded_lengths"),
        ):
            loggers[key] = LogVectorOutput(station.diagram.GetOutputPort(port), builder, period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if hardware:
        simulator.set_target_realtime_rate(0.0 if clock is not None else scenario.hardware.realtime_rate)
    elif scenario.simulation.plant_time_step == 0.0:
        ApplySimulatorConfig(scenario.simulation.simulator, simulator)
    context = simulator.get_mutable_context()
    if not hardware:
        plant = station.plant
        plant_context = plant.GetMyMutableContextFromRoot(context)
        plant.SetPositions(plant_context, robot.info.to_drake_q(q0))
        plant.SetVelocities(plant_context, np.zeros(plant.num_velocities()))
    built = CableRobotDiagram(
        scenario=scenario,
        robot=robot,
        trajectory=trajectory,
        q0=q0,
        diagram=diagram,
        station=station,
        controller=controller,
        source=source,
        simulator=simulator,
        loggers=loggers,
        initial_context=context.Clone(),
        reference_ticks=ticks,
        estimator=estimator,
        preflight_failure=None if hardware else preflight(robot, q0, a0),
    )
    built.reset()
    return built

"""One station for simulation and hardware: the robot behind one port contract, built for the
simulated plant or for the real (or emulated) arm — manipulation's ``MakeHardwareStation`` idea.

A :class:`Station` is a Drake ``Diagram`` with these ports (model order throughout):

=============================  ============================================================
input ``actuation``            a* = [f (m) [N]; τ (p) [N or N·m]], the controller's output
input ``state_estimate``       [q; q̇] (2n), the controller's belief; the hardware station turns
                               a* into cable-length commands from it (the simulated one has none)
output ``lengths``             (m,) measured cable lengths [m] (simulation: only with measured
                               feedback, from the noisy sensor)
output ``encoders``            the directly actuated joints' encoders [rad or m] (same)
output ``state``               [q; q̇] (2n), the simulated plant's true state (simulation only)
output ``plant_state``         the plant's state in Drake's order (simulation only; for logs)
outputs ``tensions``,          the arm's load cells [N], its status vector
``status``,                    (:data:`~drake_cable.systems.hardware_interface.HardwareStatus`)
``commanded_lengths``          and the last length command [m] (hardware only)
=============================  ============================================================

:func:`make_station` builds the one a scenario asks for: ``mode: simulation`` → the robot's
MultibodyPlant driven by the cable system (:func:`~drake_cable.systems.robot_plant.add_cable_robot`),
with the noisy length sensor and joint encoders when ``feedback.mode`` is ``measured``;
``mode: hardware`` → a :class:`~drake_cable.systems.hardware_interface.HardwareInterface` on the
link ``scenario.hardware`` describes (or the given transport / lock-step clock of an emulated arm).
The closed loop around either is :mod:`drake_cable.closed_loop`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from drake_cable.config.scenario import Scenario
from drake_cable.errors import ScenarioError
from drake_cable.hardware.links import open_transport
from drake_cable.model.robot import CableRobot
from drake_cable.systems.hardware_interface import HardwareInterface
from drake_cable.systems.robot_plant import add_cable_robot
from drake_cable.systems.sensors import CableLengthSensor, JointEncoders

__all__ = ["Station", "make_station"]


@dataclass
class Station:
    """A built station (see the module docstring).

    Attributes:
        diagram: the station's ``Diagram`` (add it to a builder; its ports are listed above).
        robot: the robot model it was built for.
        kind: ``"simulation"`` or ``"hardware"``.
        plant: the simulated ``MultibodyPlant`` (simulation), else None.
        hardware: the :class:`HardwareInterface` (hardware), else None.
    """

    diagram: Diagram
    robot: CableRobot
    kind: str
    plant: object = None
    hardware: HardwareInterface | None = None

    def has_port(self, name: str) -> bool:
        """Whether the station has the output port ``name`` (``state`` only where simulated)."""
        return self.diagram.HasOutputPort(name)

    def close(self) -> None:
        """Release what the station holds outside of Drake (hardware: the link to the arm)."""
        if self.hardware is not None:
            self.hardware.close()


def _simulated(scenario: Scenario, robot: CableRobot, period: float) -> Station:
    sim = scenario.simulation
    builder = DiagramBuilder()
    systems = add_cable_robot(builder, robot, time_step=sim.plant_time_step, force_mode=sim.force_mode)
    plant = systems.plant
    builder.ExportInput(systems.actuation.GetInputPort("actuation"), "actuation")
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    if robot.info.identity:  # the plant's own state is already in the model's order
        builder.ExportOutput(plant.get_state_output_port(), "state")
    else:  # from Drake's coordinate order to the model's
        n = robot.n
        P = np.zeros((2 * n, 2 * n))
        P[np.arange(n), robot.info.q_index] = 1.0
        P[n + np.arange(n), n + robot.info.v_index] = 1.0
        to_model = builder.AddSystem(MatrixGain(P))
        to_model.set_name("state_to_model_order")
        builder.Connect(plant.get_state_output_port(), to_model.get_input_port())
        builder.ExportOutput(to_model.get_output_port(), "state")
    fb = scenario.feedback
    if fb.mode == "measured":
        sensor = builder.AddSystem(
            CableLengthSensor(robot, sigma=fb.length_noise, seed=fb.seed, period=period)
        )
        sensor.set_name("cable_length_sensor")
        builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("plant_state"))
        builder.ExportOutput(sensor.GetOutputPort("lengths"), "lengths")
        if robot.p:
            encoders = builder.AddSystem(
                JointEncoders(
                    robot,
                    sigma=fb.encoder_noise,
                    seed=fb.seed + 1,
                    period=period,
                    resolution=fb.encoder_resolution,
                )
            )
            encoders.set_name("joint_encoders")
            builder.Connect(plant.get_state_output_port(), encoders.GetInputPort("plant_state"))
            builder.ExportOutput(encoders.GetOutputPort("encoders"), "encoders")
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(diagram, robot, "simulation", plant=plant)


def _hardware(
    scenario: Scenario, robot: CableRobot, period: float, q0: np.ndarray, *, transport, lcm, clock
) -> Station:
    hw = scenario.hardware
    owns = transport is None
    if transport is None:
        transport = open_transport(hw, "controller", lcm=lcm)
    try:
        interface = HardwareInterface(
            robot,
            transport,
            period,
            hw,
            q_initial=q0,
            known=robot.actuated_coordinates,
            owns_transport=owns,
            clock=clock,
        )
    except ValueError as exc:
        if owns:
            transport.close()
        raise ScenarioError(f"{scenario.source or scenario.name}: hardware: {exc}") from None
    interface.set_name("hardware")
    builder = DiagramBuilder()
    builder.AddSystem(interface)
    builder.ExportInput(interface.GetInputPort("actuation"), "actuation")
    builder.ExportInput(interface.GetInputPort("state_estimate"), "state_estimate")
    for name in ("lengths", "encoders", "tensions", "status", "commanded_lengths"):
        builder.ExportOutput(interface.GetOutputPort(name), name)
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(diagram, robot, "hardware", hardware=interface)


def make_station(
    scenario: Scenario, robot: CableRobot, q0: np.ndarray, *, transport=None, lcm=None, clock=None
) -> Station:
    """The station of ``scenario`` for ``robot`` starting at ``q0`` (see the module docstring).

    Hardware only: ``transport`` (the controller end of a link, not closed by the station) or
    ``lcm`` (a ``DrakeLcm`` to open the LCM link on) replaces the link ``scenario.hardware``
    describes; ``clock`` is an emulated arm's lock-step clock (:mod:`drake_cable.emulator.lockstep`).
    """
    period = scenario.controller.period
    if scenario.mode == "hardware":
        return _hardware(scenario, robot, period, q0, transport=transport, lcm=lcm, clock=clock)
    if transport is not None or lcm is not None or clock is not None:
        raise ScenarioError(
            f"{scenario.name}: a transport, LCM object or clock is only used in mode hardware"
        )
    return _simulated(scenario, robot, period)

"""Add a cable robot's plant and its cables to a ``DiagramBuilder`` in one call."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from drake_cable.model.plant import build_plant
from drake_cable.model.robot import CableRobot
from drake_cable.systems.cable_actuation import CableActuation


@dataclass
class CableRobotSystems:
    """What :func:`add_cable_robot` added: the simulated plant and the cable system.

    ``actuation`` has the ``actuation`` input port (a = [f; τ], model order) to connect.
    """

    plant: MultibodyPlant
    actuation: CableActuation


def add_cable_robot(
    builder: DiagramBuilder,
    robot: CableRobot,
    *,
    time_step: float = 0.0,
    force_mode: str = "generalized",
    name: str | None = None,
) -> CableRobotSystems:
    """Add a plant built from ``robot``'s model and a :class:`CableActuation` feeding it.

    Args:
        builder: the diagram builder.
        robot: the robot (its own plant stays private; a fresh plant is built for simulation).
        time_step: 0 for a continuous plant, else the discrete plant's step [s] (≤ 1 ms).
        force_mode: ``"generalized"`` (default) or ``"spatial"`` (see :class:`CableActuation`).
        name: prefix of the systems' names (default: the robot's name).
    """
    name = name or robot.name
    plant = build_plant(robot.spec, time_step).plant
    plant.set_name(f"{name}.plant")
    builder.AddSystem(plant)
    actuation = builder.AddSystem(CableActuation(robot, force_mode=force_mode))
    actuation.set_name(f"{name}.cables")
    builder.Connect(plant.get_state_output_port(), actuation.GetInputPort("plant_state"))
    if force_mode == "spatial":  # in generalized mode the list would always be empty
        builder.Connect(
            actuation.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port()
        )
    builder.Connect(
        actuation.GetOutputPort("generalized_forces"), plant.get_applied_generalized_force_input_port()
    )
    return CableRobotSystems(plant, actuation)

"""Robot models: model files, plants, the kinematic tree, cables and the tri-space map."""

from drake_cable.model.cable_tables import CableTables
from drake_cable.model.kinematic_tree import KinematicTree
from drake_cable.model.loader import load_spec, parse_spec, parse_spec_text
from drake_cable.model.model_library import bundled_models
from drake_cable.model.robot import CableRobot, load_robot
from drake_cable.model.schema import RobotSpec
from drake_cable.model.tick_terms import TickTerms

__all__ = [
    "CableRobot",
    "CableTables",
    "KinematicTree",
    "RobotSpec",
    "TickTerms",
    "bundled_models",
    "load_robot",
    "load_spec",
    "parse_spec",
    "parse_spec_text",
]

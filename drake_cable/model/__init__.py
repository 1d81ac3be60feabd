"""Robot models: model files, plants, cables and the tri-space map."""

from drake_cable.model.robot import CableRobot, TickTerms, bundled_models, load_robot
from drake_cable.model.schema import RobotSpec, load_spec, parse_spec, parse_spec_text

__all__ = [
    "CableRobot",
    "RobotSpec",
    "TickTerms",
    "bundled_models",
    "load_robot",
    "load_spec",
    "parse_spec",
    "parse_spec_text",
]

"""drake-cable: tri-space operational control of redundant cable-driven parallel robots on Drake.

Implements Bhattacharya et al., "Tri-Space Operational Control of Redundant Multilink and
Hybrid Cable-Driven Parallel Robots Using an Iterative-Learning based Reactive Approach",
IEEE TCST 31(6), 2023.
"""

from drake_cable.errors import DrakeCableError, ModelError, ScenarioError, TrajectoryError
from drake_cable.model import CableRobot, TickTerms, bundled_models, load_robot

__version__ = "0.1.0"

__all__ = [
    "CableRobot",
    "DrakeCableError",
    "ModelError",
    "ScenarioError",
    "TickTerms",
    "TrajectoryError",
    "bundled_models",
    "load_robot",
]
